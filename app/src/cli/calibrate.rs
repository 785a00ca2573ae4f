//! `touchline calibrate --sim --seed K [--json]`: the automatic camera
//! calibration (thesis §5.2.1.2, automated: `touchline_agent::humanoid::camera_calibration`)
//! on a simulated NAO whose cameras have hidden offsets of up to 3°
//! (`assets/sim/camera_calibration.toml`). It prints the figure of
//! [`calibration_figure`]: per camera the true and estimated offsets, the
//! worst angle error and the reprojection error.

use crate::tools::ToolError;
use clap::Args;
use touchline_agent::humanoid::body_model::BodyModel;
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::humanoid::camera_calibration::AutoCalibrationParams;
use touchline_agent::humanoid::pose_history::PoseHistoryParams;
use touchline_agent::humanoid::projection::CameraParams;
use touchline_sim::scenarios::camera_calibration_scenario::{
    CalibrationFigure, CalibrationScenario, calibration_figure,
};
use touchline_sim::scenarios::pose_sync::{PoseSyncFigure, PoseSyncScenario, pose_sync_figure};
use touchline_sim::scenarios::projection_error::{
    ProjectionErrorFigure, ProjectionErrorScenario, projection_error_figure,
};

#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// Calibrate a simulated robot (the only robot there is without hardware).
    #[arg(long)]
    sim: bool,
    /// Draws the simulated robot's hidden offsets and the corner noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the figure as one JSON object.
    #[arg(long)]
    json: bool,
    /// Instead, the projection figures: ground error by distance with the
    /// true, the uncorrected and the fitted calibration, and the pose
    /// synchronisation (Algorithm 10) while the head turns.
    #[arg(long)]
    figures: bool,
}

/// `calibrate --sim --figures`: what the projection model and the pose
/// synchronisation are worth on the simulated robot.
#[derive(serde::Serialize)]
pub struct ProjectionFigures {
    pub projection_error: ProjectionErrorFigure,
    pub pose_sync: PoseSyncFigure,
}

/// The projection figures for `seed`, from the built-in scenarios.
pub fn projection_figures(seed: u64) -> Result<ProjectionFigures, ToolError> {
    let model = BodyModel::builtin_nao();
    let cameras = CameraParams::builtin();
    let failed = |what: &str, e: String| ToolError::Runtime(anyhow::anyhow!("{what}: {e}"));
    let projection_error = projection_error_figure(
        &ProjectionErrorScenario::builtin(),
        &CalibrationScenario::builtin(),
        &model,
        &cameras,
        &AutoCalibrationParams::builtin(),
        seed,
    )
    .map_err(|e| failed("projection error", e.to_string()))?;
    let pose_sync = pose_sync_figure(
        &PoseSyncScenario::builtin(),
        &model,
        cameras.camera(CameraId::Top),
        &PoseHistoryParams::builtin(),
    )
    .map_err(|e| failed("pose synchronisation", e.to_string()))?;
    Ok(ProjectionFigures { projection_error, pose_sync })
}

/// Runs the command and returns what to print.
pub fn run(args: &CalibrateArgs) -> Result<String, ToolError> {
    if !args.sim {
        return Err(ToolError::Usage(
            "calibrate needs --sim: there is no camera hardware, only the simulated robot".into(),
        ));
    }
    if args.figures {
        let figures = projection_figures(args.seed)?;
        return serde_json::to_string(&figures).map_err(|e| ToolError::Runtime(e.into()));
    }
    let figure = simulated_figure(args.seed)?;
    if args.json {
        serde_json::to_string(&figure).map_err(|e| ToolError::Runtime(e.into()))
    } else {
        Ok(figure_text(&figure))
    }
}

/// The built-in scenario, NAO model, cameras and fit, for `seed`.
pub fn simulated_figure(seed: u64) -> Result<CalibrationFigure, ToolError> {
    let scenario = CalibrationScenario::builtin();
    let model = BodyModel::builtin_nao();
    let figure =
        calibration_figure(&scenario, &model, &CameraParams::builtin(), &AutoCalibrationParams::builtin(), seed)
            .map_err(|e| ToolError::Runtime(anyhow::anyhow!("calibration failed: {e}")))?;
    Ok(figure)
}

/// One line per camera, then the worst error.
pub fn figure_text(f: &CalibrationFigure) -> String {
    let deg = |a: &[f64; 3]| format!("roll {:+.3}° pitch {:+.3}° yaw {:+.3}°", a[0], a[1], a[2]);
    let mut lines: Vec<String> = f
        .cameras
        .iter()
        .map(|c| {
            format!(
                "{:?} camera: true {}; estimated {}; max error {:.3}°; reprojection {:.2} px rms ({} points)",
                c.camera,
                deg(&c.true_offsets_deg),
                deg(&c.estimated_offsets_deg),
                c.max_abs_error_deg,
                c.reprojection_px_rms,
                c.points
            )
        })
        .collect();
    lines.push(format!(
        "seed {}: max angle error {:.3}°, reprojection {:.2} px rms",
        f.seed, f.max_abs_error_deg, f.reprojection_px_rms
    ));
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_projection_figures_meet_the_issues_targets_with_the_true_calibration() {
        let text = run(&CalibrateArgs { sim: true, seed: 1, json: true, figures: true }).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let at = |d: f64| {
            v["projection_error"]["true_calibration"]
                .as_array()
                .unwrap()
                .iter()
                .find(|e| e["distance_m"].as_f64() == Some(d))
                .map(|e| e["median_m"].as_f64().unwrap())
                .unwrap()
        };
        assert!(at(1.0) <= 0.01 && at(3.0) <= 0.03, "{text}");
        let sync = &v["pose_sync"];
        assert!(sync["nearest"]["median_m"].as_f64() < sync["without_sync"]["median_m"].as_f64(), "{text}");
    }

    #[test]
    fn without_sim_it_is_bad_usage() {
        let e = run(&CalibrateArgs { sim: false, seed: 1, json: true, figures: false }).unwrap_err();
        assert!(matches!(e, ToolError::Usage(ref m) if m.contains("--sim")), "{e}");
    }

    #[test]
    fn text_names_both_cameras_and_the_worst_error() {
        let text = run(&CalibrateArgs { sim: true, seed: 2, json: false, figures: false }).unwrap();
        assert!(text.contains("Top camera") && text.contains("Bottom camera"), "{text}");
        let f = simulated_figure(2).unwrap();
        assert!(text.contains(&format!("max angle error {:.3}°", f.max_abs_error_deg)), "{text}");
    }
}
