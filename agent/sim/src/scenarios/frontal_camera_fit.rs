//! Calibration of the frontal camera's width→distance relation from
//! simulator captures, as the thesis does from measurements (§4.3.3.3,
//! Table 4.5, Fig. 4.22): a ball held on the camera's axis at its height is
//! captured at setpoint distances; a 3rd-degree polynomial is fitted to the
//! (width, distance) pairs of the narrow blobs, and a straight line to
//! those of the wide blobs of near balls, where the cubic turns.
//!
//! The fitted coefficients are stored in `assets/agent/msl.toml`; a test
//! re-captures, re-fits and checks they still match. To refit, run
//! `cargo test -p touchline-agent --release -- --ignored --nocapture print_frontal_camera_fit`.

use crate::sensors::goalkeeper_sensors::{FrontalCameraModel, SensorPoint};
use serde::{Deserialize, Serialize};
use touchline_agent::math::polynomial_fit::fit_polynomial;
use touchline_agent::math::rng::SimRng;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSetup {
    /// Setpoint distances along the axis: first, last and step, m (the
    /// thesis used 1 to 9 m by 1 m).
    pub distances: [f64; 3],
    /// Captures at each setpoint.
    pub frames_per_setpoint: usize,
    pub seed: u64,
    /// Wider blobs than this get the line: the cubic turns beyond it. The
    /// thesis splits at 100 px, its ball at about 2 m; this is ours there, px.
    pub split_width_px: f64,
}

/// One captured blob width at a taped distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capture {
    pub distance: f64,
    pub width_px: f64,
}

/// The fitted relation, as the agent's `[airborne.frontal_camera]` holds it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrontalFit {
    pub split_width_px: f64,
    pub cubic: [f64; 4],
    pub linear: [f64; 2],
    pub min_width_px: f64,
    pub max_width_px: f64,
}

/// Captures of a ball of `ball_radius` on the camera's axis at its mount
/// height, through the real (noisy) camera.
pub fn capture(camera: &FrontalCameraModel, ball_radius: f64, setup: &CalibrationSetup) -> Vec<Capture> {
    let [first, last, step] = setup.distances;
    let mut rng = SimRng::seeded(setup.seed);
    let mut out = Vec::new();
    let setpoints = ((last - first) / step).round().max(0.0) as usize;
    for k in 0..=setpoints {
        let distance = first + k as f64 * step;
        let at = SensorPoint { depth: distance, left: 0.0, up: 0.0 };
        for _ in 0..setup.frames_per_setpoint {
            if let Some(blob) = camera.measure(at, ball_radius, &mut rng) {
                out.push(Capture { distance, width_px: blob.width as f64 });
            }
        }
    }
    out
}

/// Least-squares cubic below the split and line above it; `None` when
/// either side has too few captures.
pub fn fit(captures: &[Capture], split_width_px: f64) -> Option<FrontalFit> {
    let (narrow, wide): (Vec<Capture>, Vec<Capture>) = captures.iter().partition(|c| c.width_px <= split_width_px);
    let widths = |cs: &[Capture]| cs.iter().map(|c| c.width_px).collect::<Vec<_>>();
    let distances = |cs: &[Capture]| cs.iter().map(|c| c.distance).collect::<Vec<_>>();
    let cubic = fit_polynomial(&widths(&narrow), &distances(&narrow), 3)?;
    let linear = fit_polynomial(&widths(&wide), &distances(&wide), 1)?;
    let all = widths(captures);
    Some(FrontalFit {
        split_width_px,
        cubic: [cubic[0], cubic[1], cubic[2], cubic[3]],
        linear: [linear[0], linear[1]],
        min_width_px: all.iter().copied().fold(f64::INFINITY, f64::min),
        max_width_px: all.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

/// Captures with the shipped goalkeeper camera and fits them.
pub fn calibrate(camera: &FrontalCameraModel, ball_radius: f64, setup: &CalibrationSetup) -> Option<FrontalFit> {
    fit(&capture(camera, ball_radius, setup), setup.split_width_px)
}

impl FrontalFit {
    /// The fitted keys as TOML lines for `[airborne.frontal_camera]`.
    pub fn to_toml(&self) -> String {
        let [c0, c1, c2, c3] = self.cubic;
        let [a0, a1] = self.linear;
        format!(
            "split_width_px = {:?}\ncubic = [{c0:e}, {c1:e}, {c2:e}, {c3:e}]\nlinear = [{a0:e}, {a1:e}]\n\
             min_width_px = {:?}\nmax_width_px = {:?}\n",
            self.split_width_px, self.min_width_px, self.max_width_px
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::agent_params;
    use crate::fixtures::msl;
    use crate::world::simulator::tests::sim_params;
    use touchline_agent::ball::frontal_ball_distance::{FrontalCameraParams, distance_from_width};
    use touchline_agent::math::polynomial_fit::eval_polynomial;

    fn fresh_fit() -> FrontalFit {
        let gk = sim_params().goalkeeper_sensors;
        calibrate(&gk.frontal_camera, msl().ball.radius, &gk.calibration).unwrap()
    }

    fn stored() -> FrontalCameraParams {
        agent_params().airborne.frontal_camera
    }

    #[test]
    #[ignore = "prints the fit to paste into assets/agent/msl.toml"]
    fn print_frontal_camera_fit() {
        println!("{}", fresh_fit().to_toml());
    }

    #[test]
    fn stored_coefficients_match_a_fresh_fit() {
        let fit = fresh_fit();
        let p = stored();
        let hint = format!("refit: paste into [airborne.frontal_camera]\n{}", fit.to_toml());
        assert_eq!(p.split_width_px, fit.split_width_px, "{hint}");
        assert!((p.min_width_px - fit.min_width_px).abs() < 0.5 && (p.max_width_px - fit.max_width_px).abs() < 0.5);
        let mut w = fit.min_width_px;
        while w <= fit.max_width_px {
            let want =
                if w <= fit.split_width_px { eval_polynomial(&fit.cubic, w) } else { eval_polynomial(&fit.linear, w) };
            let got = distance_from_width(&p, w).unwrap();
            assert!((got - want).abs() < 1e-3, "at {w} px: stored {got} m, fresh {want} m\n{hint}");
            w += 1.0;
        }
    }

    #[test]
    fn the_estimate_follows_the_true_distance_over_the_range() {
        let p = stored();
        let camera = sim_params().goalkeeper_sensors.frontal_camera;
        let radius = msl().ball.radius;
        let f = camera.nominal_focal_px();
        let (mut worst, mut worst_theory) = (0.0_f64, 0.0_f64);
        let mut d = 1.0;
        while d <= 8.0 {
            let blob = camera.ideal_blob(SensorPoint { depth: d, left: 0.0, up: 0.0 }, radius).unwrap();
            let w = blob.width as f64;
            let estimate = distance_from_width(&p, w).unwrap();
            worst = worst.max((estimate - d).abs() / d);
            // The datasheet's pinhole (eq. 4.7) inverted, for comparison.
            worst_theory = worst_theory.max((2.0 * radius * f / w - d).abs() / d);
            d += 0.25;
        }
        assert!(worst < 0.08, "fitted relation off by {:.1} %", 100.0 * worst);
        assert!(worst_theory > 2.0 * worst, "the theory ({worst_theory}) should do worse than the fit ({worst})");
    }
}
