//! The kicker calibration of thesis §6.1.4–6.1.5, end to end in the
//! simulator, and its effect on shots at the goal (Table 6.1).
//!
//! **Calibration.** The robot stands still with the ball in its grabber and
//! the laser behind it, in the kick plane. For each power setpoint it kicks
//! a few times; each kick is scanned ([`crate::sensors::laser_scanner`]), the scans
//! analysed ([`touchline_agent::kick::lob_analyzer`]) into a lob distance D and height H, and
//! the measurements build the robot's kick table.
//!
//! **Evaluation.** The robot, `x` from the goal line and moving towards it at
//! one of several speeds, aims each lob to cross the line at a target height:
//! the lob distance through that point ([`lob_distance_through`]) is ordered
//! through the table, and the simulated kicker and flight decide where the
//! ball really crosses the line. A shot is **on height** when the ball's
//! bottom crosses between `min_height` (a lob, not a ground shot a
//! goalkeeper simply blocks) and the crossbar less one ball (its top then
//! passes under the bar), **too high** above that and **too low** below. The
//! same shots are played with the thesis' robot-speed compensation, without
//! it (k = 0: a table that only knows a robot at rest, as the previous
//! method), and with the compensation that keeps the aimed point
//! ([`touchline_agent::kick::kick_power::kick_speed_through`]).

use crate::matches::statistics::{median, quantile};
use crate::sensors::laser_scanner::{LaserScanner, LaserScannerParams, Segment};
use crate::world::ball_flight::{BallFlightParams, GRAVITY, fly_in_plane};
use crate::world::kicker::KickerParams;
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::Vec2;
use touchline_agent::kick::kick_power::{
    KickPowerError, KickPowerParams, KickTable, KickTableError, Reach, lob_distance_through, lob_height,
};
use touchline_agent::kick::lob_analyzer::{
    LaserRecording, LobAnalysis, LobAnalysisError, LobAnalyzerParams, LobMeasurement, analyze_lob, build_kick_table,
};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;

/// `assets/sim/kick_calibration.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KickCalibrationParams {
    pub seed: u64,
    /// The robot whose table is built.
    pub robot: u8,
    /// Flight integration step, s.
    pub physics_dt: f64,
    pub kicker: KickerParams,
    pub laser: LaserScannerParams,
    pub analyzer: LobAnalyzerParams,
    pub capture: CaptureParams,
    pub evaluation: EvaluationParams,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureParams {
    /// Kicker power setpoints.
    pub powers: Vec<f64>,
    /// Kicks per setpoint (the thesis kicks twice).
    pub trials: usize,
    /// Scanning with the plane still before the kick, s.
    pub before_kick: f64,
    /// Scanning after the kick, s.
    pub after_kick: f64,
    /// The lab around the kick plane besides the robot: floor, walls, as
    /// segments [x0, y0, x1, y1] in the kick plane, m.
    pub scene: Vec<[f64; 4]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationParams {
    /// Distances from the ball to the goal line at the kick, m.
    pub ball_distances: Vec<f64>,
    /// Robot speeds towards the goal at the kick, m/s.
    pub robot_speeds: Vec<f64>,
    /// Shots per distance and speed.
    pub repeats: usize,
    /// Aimed height of the ball's bottom on the goal line, m.
    pub target_height: f64,
    /// Lowest useful height of the ball's bottom on the goal line, m.
    pub min_height: f64,
    /// A shot's flight is followed this long, s.
    pub flight_time: f64,
}

impl KickCalibrationParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: KickCalibrationParams = parse_toml(text, source_name)?;
        let bad = |m: &str| Err(invalid(source_name, m));
        if !(p.physics_dt > 0.0 && p.laser.scan_period > 0.0) {
            return bad("physics_dt and laser.scan_period must be positive");
        }
        if p.laser.beams() == 0 {
            return bad("laser needs angle_step > 0 and angle_max >= angle_min");
        }
        if let Some(problem) = p.analyzer.problem() {
            return bad(problem);
        }
        if p.capture.powers.len() < 2 || p.capture.trials == 0 {
            return bad("capture needs at least 2 powers and 1 trial");
        }
        if p.capture.before_kick < p.laser.scan_period * p.analyzer.background_scans as f64 {
            return bad("capture.before_kick must hold analyzer.background_scans scans");
        }
        let e = &p.evaluation;
        if e.ball_distances.is_empty() || e.robot_speeds.is_empty() || e.repeats == 0 {
            return bad("evaluation needs distances, speeds and at least 1 repeat");
        }
        if e.min_height > e.target_height {
            return bad("evaluation.min_height must not exceed target_height");
        }
        Ok(p)
    }
}

/// The world the kicks happen in: the league's ball and robot and the
/// simulator's ball flight.
#[derive(Clone, Debug)]
pub struct KickWorld {
    pub ball_radius: f64,
    pub rolling_deceleration: f64,
    pub robot_radius: f64,
    pub robot_height: f64,
    pub goal_height: f64,
    pub flight: BallFlightParams,
}

impl KickWorld {
    pub fn new(profile: &LeagueProfile, flight: &BallFlightParams) -> Self {
        Self {
            ball_radius: profile.ball.radius,
            rolling_deceleration: profile.ball.rolling_deceleration,
            robot_radius: profile.robot.radius,
            robot_height: profile.robot.height,
            goal_height: profile.field.goal_height,
            flight: flight.clone(),
        }
    }
}

/// The true lob of one kick from a robot at rest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrueLob {
    pub distance: f64,
    pub height: f64,
}

/// One scanned calibration kick, in full, for the lob analyzer panel.
#[derive(Clone, Debug)]
pub struct CapturedKick {
    pub power: f64,
    pub trial: usize,
    pub recording: LaserRecording,
    pub analysis: Result<LobAnalysis, LobAnalysisError>,
    pub truth: TrueLob,
    /// Laser position in the kick plane: add it to a laser-frame point to get
    /// kick-plane coordinates (robot centre on the ground at the origin).
    pub laser_position: [f64; 2],
    /// The static scene's segments, kick plane, robot body included.
    pub scene: Vec<Segment>,
}

/// One calibration kick as reported.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibrationKick {
    pub power: f64,
    pub trial: usize,
    pub measured_distance: f64,
    pub measured_height: f64,
    pub true_distance: f64,
    pub true_height: f64,
    pub rms_residual: f64,
    pub centres_fitted: usize,
}

/// Table 6.1's figures for one way of commanding the shots.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KickFigures {
    /// k used by the shots.
    pub velocity_transfer: f64,
    pub shots: usize,
    pub shots_on_height: usize,
    pub shots_too_high: usize,
    pub shots_too_low: usize,
    /// shots_on_height / shots.
    pub efficiency: f64,
    /// Shots whose kicker speed lay outside the table.
    pub shots_clamped: usize,
    /// |true lob distance − wanted|, m.
    pub d_error_m_median: Option<f64>,
    pub d_error_m_p90: Option<f64>,
    /// |true apex height − wanted|, m.
    pub h_error_m_median: Option<f64>,
    /// |height on the goal line − target|, m.
    pub line_height_error_m_median: Option<f64>,
    /// The same, for the robot moving at the fastest evaluated speed.
    pub d_error_m_median_fastest: Option<f64>,
    /// The counts and distance error at each evaluated robot speed.
    pub by_robot_speed: Vec<SpeedFigures>,
}

/// Table 6.1's counts for the shots at one robot speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpeedFigures {
    pub robot_speed: f64,
    pub shots: usize,
    pub shots_on_height: usize,
    pub shots_too_high: usize,
    pub shots_too_low: usize,
    pub d_error_m_median: Option<f64>,
}

/// Everything the calibration run gives.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KickCalibration {
    pub table: KickTable,
    pub kicks: Vec<CalibrationKick>,
    /// Largest analyzer error over the calibration kicks, m.
    pub analyzer_d_error_m_max: f64,
    pub analyzer_h_error_m_max: f64,
    /// The table's lob distance at each setpoint against the kicker's
    /// noiseless one, worst relative error.
    pub table_d_error_fraction_max: f64,
    /// V_kick = V0 − k·V_robot·cos θ (thesis §6.1.5).
    pub compensated: KickFigures,
    /// k = 0.
    pub uncompensated: KickFigures,
    /// The kicker speed that keeps the aimed point on the goal line.
    pub through_point: KickFigures,
}

/// How the evaluation's shots are ordered through the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ShotMethod {
    /// [`KickTable::command`] for the lob distance through the aimed point.
    LobDistance,
    /// [`KickTable::command_through`] the aimed point.
    ThroughPoint,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KickCalibrationError {
    #[error("kick at power {power} (trial {trial}): {source}")]
    Analysis { power: f64, trial: usize, source: LobAnalysisError },
    #[error("kick table: {0}")]
    Table(#[from] KickTableError),
    #[error("shot: {0}")]
    Shot(#[from] KickPowerError),
}

/// Salts of the random streams.
const LASER_STREAM: u64 = 0x1a5e;
const KICKER_STREAM: u64 = 0x4b1c;
const SHOT_STREAM: u64 = 0x5407;

/// The robot's body as seen in the kick plane: its back, top and front.
fn scene(world: &KickWorld, params: &CaptureParams) -> Vec<Segment> {
    let (r, h) = (world.robot_radius, world.robot_height);
    let mut s: Vec<Segment> = params.scene.iter().map(|&[a, b, c, d]| [[a, b], [c, d]]).collect();
    s.extend([[[-r, 0.0], [-r, h]], [[-r, h], [r, h]], [[r, h], [r, 0.0]]]);
    s
}

/// Scans one kick at `power` (the `trial`-th there) from a robot at rest;
/// `kicker_rng` draws the kick's spread, `laser_rng` the range noise.
pub fn capture_kick(
    world: &KickWorld,
    params: &KickCalibrationParams,
    power: f64,
    trial: usize,
    kicker_rng: &mut SimRng,
    laser_rng: SimRng,
) -> CapturedKick {
    let exit = params.kicker.kick(power, 0.0, kicker_rng);
    let r = world.ball_radius;
    // The ball rests against the robot's front and is kicked from there.
    let start = world.robot_radius + r;
    let cap = &params.capture;
    let path = fly_in_plane(
        exit.horizontal,
        exit.vertical,
        cap.after_kick,
        params.physics_dt,
        world.rolling_deceleration,
        &world.flight,
    );
    let scene = scene(world, cap);
    let mut laser = LaserScanner::new(params.laser.clone(), scene.clone(), laser_rng);
    let dt = params.physics_dt;
    let recording = laser.record(cap.before_kick + cap.after_kick, |t| {
        let since = t - cap.before_kick;
        if since < 0.0 {
            return Some(([start, r], r));
        }
        let k = ((since / dt).floor() as usize).min(path.len() - 1);
        let (a, b) = (path[k], path[(k + 1).min(path.len() - 1)]);
        let f = ((since - a.time) / dt).clamp(0.0, 1.0);
        let along = a.along + f * (b.along - a.along);
        let height = a.height + f * (b.height - a.height);
        Some(([start + along, height + r], r))
    });
    let analysis = analyze_lob(&recording, r, &params.analyzer);
    let truth = TrueLob {
        distance: 2.0 * exit.horizontal * exit.vertical / GRAVITY,
        height: exit.vertical * exit.vertical / (2.0 * GRAVITY),
    };
    CapturedKick { power, trial, recording, analysis, truth, laser_position: params.laser.position, scene }
}

/// Every calibration kick, scanned and analysed, setpoint by setpoint
/// (`capture.trials` each), as [`run_kick_calibration`] uses them.
pub fn capture_calibration_kicks(world: &KickWorld, params: &KickCalibrationParams) -> Vec<CapturedKick> {
    let mut root = SimRng::seeded(params.seed);
    let mut kicker_rng = root.fork(KICKER_STREAM);
    let mut laser_root = root.fork(LASER_STREAM);
    let mut kicks = Vec::new();
    for &power in &params.capture.powers {
        for trial in 0..params.capture.trials {
            let laser_rng = laser_root.fork(kicks.len() as u64);
            kicks.push(capture_kick(world, params, power, trial, &mut kicker_rng, laser_rng));
        }
    }
    kicks
}

/// The kick table of `robot` from analysed calibration kicks, with each kick's report.
pub fn calibrate(robot: u8, kicks: &[CapturedKick]) -> Result<(KickTable, Vec<CalibrationKick>), KickCalibrationError> {
    let mut reports = Vec::new();
    let mut measurements = Vec::new();
    for kick in kicks {
        let (power, trial) = (kick.power, kick.trial);
        let a =
            kick.analysis.as_ref().map_err(|e| KickCalibrationError::Analysis { power, trial, source: e.clone() })?;
        measurements.push(LobMeasurement { power, distance: a.fit.distance, height: a.fit.height });
        reports.push(CalibrationKick {
            power,
            trial,
            measured_distance: a.fit.distance,
            measured_height: a.fit.height,
            true_distance: kick.truth.distance,
            true_height: kick.truth.height,
            rms_residual: a.fit.rms_residual,
            centres_fitted: a.fit.fitted_scans.len(),
        });
    }
    Ok((build_kick_table(robot, &measurements)?, reports))
}

/// Calibrates the robot's kicker and evaluates shots through its table.
pub fn run_kick_calibration(
    world: &KickWorld,
    params: &KickCalibrationParams,
    kick_power: &KickPowerParams,
) -> Result<KickCalibration, KickCalibrationError> {
    let (table, kicks) = calibrate(params.robot, &capture_calibration_kicks(world, params))?;
    let max_of = |f: &dyn Fn(&CalibrationKick) -> f64| kicks.iter().map(f).fold(0.0, f64::max);
    let analyzer_d_error_m_max = max_of(&|k| (k.measured_distance - k.true_distance).abs());
    let analyzer_h_error_m_max = max_of(&|k| (k.measured_height - k.true_height).abs());
    let table_d_error_fraction_max = table
        .setpoints
        .iter()
        .map(|s| {
            let v = params.kicker.nominal_speed(s.power);
            let truth = v * v * (2.0 * params.kicker.elevation).sin() / GRAVITY;
            let predicted = touchline_agent::kick::kick_power::lob_distance(table.speed_at(s.power), table.elevation);
            (predicted - truth).abs() / truth
        })
        .fold(0.0, f64::max);
    let shots_seed = SimRng::seeded(params.seed).fork(SHOT_STREAM).next_u64();
    let compensated = evaluate_shots(world, params, &table, kick_power, ShotMethod::LobDistance, shots_seed)?;
    let none = KickPowerParams { velocity_transfer: 0.0 };
    let uncompensated = evaluate_shots(world, params, &table, &none, ShotMethod::LobDistance, shots_seed)?;
    let through_point = evaluate_shots(world, params, &table, kick_power, ShotMethod::ThroughPoint, shots_seed)?;
    Ok(KickCalibration {
        table,
        kicks,
        analyzer_d_error_m_max,
        analyzer_h_error_m_max,
        table_d_error_fraction_max,
        compensated,
        uncompensated,
        through_point,
    })
}

/// One evaluated shot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Shot {
    pub ball_distance: f64,
    pub robot_speed: f64,
    pub power: f64,
    pub reach: Reach,
    pub wanted_distance: f64,
    pub wanted_height: f64,
    pub true_distance: f64,
    pub true_height: f64,
    /// Bottom of the ball on the goal line, m (0 when it rolls across).
    pub line_height: f64,
}

/// Plays the evaluation's shots through `table` with `kick_power`; the same
/// `seed` draws the same kicker spread, so two settings meet the same shots.
pub fn play_shots(
    world: &KickWorld,
    params: &KickCalibrationParams,
    table: &KickTable,
    kick_power: &KickPowerParams,
    method: ShotMethod,
    seed: u64,
) -> Result<Vec<Shot>, KickPowerError> {
    let e = &params.evaluation;
    let mut rng = SimRng::seeded(seed);
    let mut shots = Vec::new();
    for &x in &e.ball_distances {
        for &v in &e.robot_speeds {
            for _ in 0..e.repeats {
                let wanted_distance = lob_distance_through(x, e.target_height, table.elevation)?;
                let robot = Vec2::new(v, 0.0);
                let cmd = match method {
                    ShotMethod::LobDistance => table.command(wanted_distance, robot, kick_power)?,
                    ShotMethod::ThroughPoint => table.command_through(x, e.target_height, robot, kick_power)?,
                };
                let exit = params.kicker.kick(cmd.power, v, &mut rng);
                let path = fly_in_plane(
                    exit.horizontal,
                    exit.vertical,
                    e.flight_time,
                    params.physics_dt,
                    world.rolling_deceleration,
                    &world.flight,
                );
                let line_height = path.windows(2).find(|w| w[0].along < x && w[1].along >= x).map_or(0.0, |w| {
                    let f = (x - w[0].along) / (w[1].along - w[0].along);
                    w[0].height + f * (w[1].height - w[0].height)
                });
                shots.push(Shot {
                    ball_distance: x,
                    robot_speed: v,
                    power: cmd.power,
                    reach: cmd.reach,
                    wanted_distance,
                    wanted_height: lob_height(cmd.lob_speed, table.elevation),
                    true_distance: 2.0 * exit.horizontal * exit.vertical / GRAVITY,
                    true_height: exit.vertical * exit.vertical / (2.0 * GRAVITY),
                    line_height,
                });
            }
        }
    }
    Ok(shots)
}

fn evaluate_shots(
    world: &KickWorld,
    params: &KickCalibrationParams,
    table: &KickTable,
    kick_power: &KickPowerParams,
    method: ShotMethod,
    seed: u64,
) -> Result<KickFigures, KickPowerError> {
    let shots = play_shots(world, params, table, kick_power, method, seed)?;
    Ok(kick_figures(&shots, world, &params.evaluation, kick_power.velocity_transfer))
}

/// Table 6.1's counts and the errors of `shots`.
pub fn kick_figures(shots: &[Shot], world: &KickWorld, e: &EvaluationParams, velocity_transfer: f64) -> KickFigures {
    let bar = world.goal_height - 2.0 * world.ball_radius;
    let too_high = shots.iter().filter(|s| s.line_height > bar).count();
    let too_low = shots.iter().filter(|s| s.line_height < e.min_height).count();
    let on = shots.len() - too_high - too_low;
    let errors = |f: &dyn Fn(&Shot) -> f64| shots.iter().map(f).collect::<Vec<f64>>();
    let d = errors(&|s| (s.true_distance - s.wanted_distance).abs());
    let fastest = e.robot_speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let d_fast: Vec<f64> = shots
        .iter()
        .filter(|s| s.robot_speed == fastest)
        .map(|s| (s.true_distance - s.wanted_distance).abs())
        .collect();
    KickFigures {
        velocity_transfer,
        shots: shots.len(),
        shots_on_height: on,
        shots_too_high: too_high,
        shots_too_low: too_low,
        efficiency: if shots.is_empty() { 0.0 } else { on as f64 / shots.len() as f64 },
        shots_clamped: shots.iter().filter(|s| s.reach != Reach::Within).count(),
        d_error_m_median: median(&d),
        d_error_m_p90: quantile(&d, 0.9),
        h_error_m_median: median(&errors(&|s| (s.true_height - s.wanted_height).abs())),
        line_height_error_m_median: median(&errors(&|s| (s.line_height - e.target_height).abs())),
        d_error_m_median_fastest: median(&d_fast),
        by_robot_speed: e
            .robot_speeds
            .iter()
            .map(|&v| {
                let at: Vec<&Shot> = shots.iter().filter(|s| s.robot_speed == v).collect();
                let high = at.iter().filter(|s| s.line_height > bar).count();
                let low = at.iter().filter(|s| s.line_height < e.min_height).count();
                let d: Vec<f64> = at.iter().map(|s| (s.true_distance - s.wanted_distance).abs()).collect();
                SpeedFigures {
                    robot_speed: v,
                    shots: at.len(),
                    shots_on_height: at.len() - high - low,
                    shots_too_high: high,
                    shots_too_low: low,
                    d_error_m_median: median(&d),
                }
            })
            .collect(),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fixtures::kick_power_params;
    use crate::fixtures::msl;
    use crate::world::simulator::tests::sim_params;

    pub(crate) fn calibration_params() -> KickCalibrationParams {
        KickCalibrationParams::from_toml(
            include_str!("../../../../assets/sim/kick_calibration.toml"),
            "kick_calibration.toml",
        )
        .unwrap()
    }

    pub(crate) fn world() -> KickWorld {
        KickWorld::new(&msl(), &sim_params().ball_flight)
    }

    #[test]
    fn the_analyzer_recovers_each_simulated_lob() {
        let p = calibration_params();
        let c = run_kick_calibration(&world(), &p, &kick_power_params()).unwrap();
        assert_eq!(c.kicks.len(), p.capture.powers.len() * p.capture.trials);
        for k in &c.kicks {
            let tol_d = 0.02 * k.true_distance + 0.03;
            assert!((k.measured_distance - k.true_distance).abs() < tol_d, "{k:?}");
            assert!((k.measured_height - k.true_height).abs() < 0.03, "{k:?}");
            assert!(k.rms_residual < 0.02 && k.centres_fitted >= p.analyzer.min_arc_points, "{k:?}");
        }
        // The table's θ is the kicker's, and its lobs are the kicker's.
        assert!((c.table.elevation - p.kicker.elevation).abs() < 0.01, "{}", c.table.elevation);
        // Two kicks a setpoint with 3% spread in distance (1.5% in speed).
        assert!(c.table_d_error_fraction_max < 0.08, "{}", c.table_d_error_fraction_max);
    }

    #[test]
    fn the_table_predicts_the_flights_of_a_robot_at_rest() {
        // With a kicker that repeats itself exactly, what is left is the
        // analyzer's and the interpolation's error.
        let mut quiet = calibration_params();
        quiet.kicker.speed_noise_fraction = 0.0;
        quiet.kicker.elevation_noise_std = 0.0;
        quiet.evaluation.robot_speeds = vec![0.0];
        let c = run_kick_calibration(&world(), &quiet, &kick_power_params()).unwrap();
        let shots = play_shots(&world(), &quiet, &c.table, &kick_power_params(), ShotMethod::LobDistance, 11).unwrap();
        let relative: Vec<f64> =
            shots.iter().map(|s| (s.true_distance - s.wanted_distance).abs() / s.wanted_distance).collect();
        assert!(median(&relative).unwrap() < 0.015 && quantile(&relative, 1.0).unwrap() < 0.03, "{relative:?}");
        let f = kick_figures(&shots, &world(), &quiet.evaluation, 0.7);
        assert_eq!((f.shots_on_height, f.shots_clamped), (f.shots, 0), "{f:?}");
        // The default kicker spreads 3% in distance, the table's two kicks a
        // setpoint with it: most shots at rest still come in on height.
        let mut p = calibration_params();
        p.evaluation.robot_speeds = vec![0.0];
        let c = run_kick_calibration(&world(), &p, &kick_power_params()).unwrap();
        assert!(
            c.uncompensated.efficiency > 0.85
                && c.compensated == KickFigures { velocity_transfer: 0.7, ..c.uncompensated.clone() },
            "{c:?}"
        );
    }

    #[test]
    fn compensating_the_robot_speed_reduces_the_distance_error() {
        let c = run_kick_calibration(&world(), &calibration_params(), &kick_power_params()).unwrap();
        let (with, without, through) = (&c.compensated, &c.uncompensated, &c.through_point);
        assert_eq!(with.shots, without.shots);
        let (dw, dn) = (with.d_error_m_median_fastest.unwrap(), without.d_error_m_median_fastest.unwrap());
        assert!(dw < 0.5 * dn, "{dw} vs {dn}");
        assert!(with.d_error_m_median.unwrap() < 0.5 * without.d_error_m_median.unwrap());
        // Without compensation the moving robot overshoots: too high.
        assert!(without.shots_too_high > 2 * with.shots_too_high.max(1), "{with:?}\n{without:?}");
        // The robot at rest is not compensated at all.
        assert_eq!(with.by_robot_speed[0], without.by_robot_speed[0]);
        // Keeping the aimed point does best on the goal line.
        let line = |f: &KickFigures| f.line_height_error_m_median.unwrap();
        assert!(line(through) < line(with) && line(through) < line(without), "{through:?}");
        assert!(through.efficiency > with.efficiency.max(without.efficiency), "{through:?}");
    }

    #[test]
    fn the_shipped_kick_tables_are_each_robots_calibration() {
        // Regenerate with `touchline kick calibrate --robot N --out assets/kick/robotN.toml` when this fails.
        let sim = crate::world::simulator::tests::sim_params();
        for (name, text) in touchline_agent::kick::kick_power::BUILTIN_KICK_TABLES {
            let shipped = KickTable::from_toml(text, name).unwrap();
            let mut params = calibration_params();
            params.robot = shipped.robot;
            params.kicker = sim.kicker_of(shipped.robot);
            let c = run_kick_calibration(&world(), &params, &kick_power_params()).unwrap();
            assert_eq!(shipped, c.table, "{name}");
        }
    }

    #[test]
    fn the_calibration_is_seeded() {
        let p = calibration_params();
        let a = run_kick_calibration(&world(), &p, &kick_power_params()).unwrap();
        let b = run_kick_calibration(&world(), &p, &kick_power_params()).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn bad_calibration_files_are_refused() {
        let text = include_str!("../../../../assets/sim/kick_calibration.toml");
        let e = KickCalibrationParams::from_toml(&text.replace("trials = 2", "trials = 0"), "k.toml").unwrap_err();
        assert!(e.message.contains("trial"), "{e}");
        let e = KickCalibrationParams::from_toml(&text.replace("min_arc_points = 6", "min_arc_points = 1"), "k.toml")
            .unwrap_err();
        assert!(e.message.contains("min_arc_points"), "{e}");
        let e = KickCalibrationParams::from_toml(&format!("{text}\nbogus = 1\n"), "k.toml").unwrap_err();
        assert!(e.message.contains("bogus"), "{e}");
    }

    #[test]
    #[ignore = "measures the kick figures; run in release with --nocapture"]
    fn kick_figures_json() {
        let c = run_kick_calibration(&world(), &calibration_params(), &kick_power_params()).unwrap();
        println!("{}", serde_json::to_string_pretty(&c).unwrap());
        println!("{}", c.table.to_toml());
        // The spread over seeds (kicker spread, laser noise).
        for seed in 1..=5 {
            let mut p = calibration_params();
            p.seed = seed;
            let c = run_kick_calibration(&world(), &p, &kick_power_params()).unwrap();
            let brief = |f: &KickFigures| {
                serde_json::json!({"efficiency": f.efficiency, "on_height": f.shots_on_height,
                    "too_high": f.shots_too_high, "too_low": f.shots_too_low, "d_error_m_median": f.d_error_m_median,
                    "line_height_error_m_median": f.line_height_error_m_median})
            };
            let line = serde_json::json!({"seed": seed, "analyzer_d_error_m_max": c.analyzer_d_error_m_max,
                "analyzer_h_error_m_max": c.analyzer_h_error_m_max, "elevation": c.table.elevation,
                "compensated": brief(&c.compensated), "uncompensated": brief(&c.uncompensated),
                "through_point": brief(&c.through_point)});
            println!("{line}");
        }
    }
}
