//! Agent parameters, loaded from `assets/agent/*.toml`: one section per
//! stage of the cycle.

use crate::ball::hard_deviation::HardDeviationParams;
use crate::ball::velocity_regression::VelocityRegressionParams;
use crate::config::{ConfigError, invalid, parse_toml};
use crate::msl::vision_noise::NoiseModel;
use crate::obstacles::obstacle_builder::ObstacleBuilderParams;
use crate::obstacles::obstacle_selection::ObstacleSelectionParams;
use crate::obstacles::obstacle_tracker::ObstacleTrackerParams;
use crate::obstacles::shared_obstacles::SharedObstacleParams;
use crate::obstacles::teammate_identification::TeammateIdentificationParams;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentParams {
    pub team: TeamParams,
    pub perception: PerceptionParams,
    pub localization: LocalizationParams,
    pub own_velocity: OwnVelocityParams,
    pub ball: BallFilterParams,
    pub airborne: crate::ball::airborne_ball::AirborneParams,
    pub obstacles: ObstacleParams,
    pub game_state: GameStateParams,
    pub strategy: StrategyParams,
    pub roles: RoleParams,
    pub behaviour: BehaviourParams,
    pub charge_limit: crate::play::charge_limit::ChargeLimitParams,
    pub pass_coordination: crate::play::pass_coordination::PassCoordinationParams,
    /// Run by the station; the team's tuning keeps it beside the robots'.
    pub coach: crate::play::coach::CoachParams,
    /// The trajectory generator (`assets/agent/mov2d.toml`).
    #[serde(skip, default = "crate::motion::mov2d::Mov2dParams::builtin")]
    pub mov2d: crate::motion::mov2d::Mov2dParams,
    /// Each robot's kick table, measured by the laser lob analyzer (`assets/kick/`).
    #[serde(skip, default = "crate::kick::kick_power::KickModels::builtin")]
    pub kick: crate::kick::kick_power::KickModels,
    /// From its own file (`assets/formations/`); the team file may name another.
    #[serde(skip, default = "crate::play::formation::Formation::builtin")]
    pub formation: crate::play::formation::Formation,
    /// The formations team control may switch to (`assets/formations/`);
    /// `formation` joins them when it is not one of them.
    #[serde(skip, default = "crate::play::formation::FormationLibrary::builtin")]
    pub formations: crate::play::formation::FormationLibrary,
    /// The Cursor role's limits (`assets/agent/cursor.toml`).
    #[serde(skip, default = "crate::remote::cursor::CursorParams::builtin")]
    pub cursor: crate::remote::cursor::CursorParams,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeamParams {
    /// Shared state goes to the team and the basestation this often, s.
    pub share_period: f64,
    /// A team mate not heard from for this long is ignored, s.
    pub team_mate_timeout: f64,
    /// The virtual ON switch at start-up.
    pub start_running: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceptionParams {
    /// Points beyond this are too noisy to use, m.
    pub max_range: f64,
    /// Points nearer than this are the robot itself, m.
    pub min_range: f64,
}

/// Stage 3; each method's own parameters live beside it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalizationParams {
    /// The method that drives the pose.
    pub method: crate::localization::LocalizationMethod,
    /// Fewer line points than this: odometry alone carries the pose.
    pub min_points: usize,
    /// At most this many line points are fitted, evenly subsampled.
    pub max_points: usize,
    pub map: crate::localization::distance_map::DistanceMapParams,
    pub heading: crate::localization::heading_check::HeadingCheckParams,
    pub tribots: crate::localization::tribots_localization::TribotsParams,
    pub particle_filter: crate::localization::particle_filter::ParticleFilterParams,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OwnVelocityParams {
    /// Poses in the regression window.
    pub window: usize,
    /// A step between two poses faster than this is a relocalization jump,
    /// not motion: the history restarts there, m/s.
    pub restart_above_speed: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallFilterParams {
    /// Candidates farther outside the field than this are discarded, m.
    pub field_margin: f64,
    /// Measurement noise σ(d) = a·d² + b·d + c (thesis eq. 4.3).
    pub noise_poly: NoiseModel,
    /// Process noise of position and velocity per second, as multiples of
    /// the measurement variance σ(d)² (thesis §4.3.1.1), 1/s and 1/s³.
    pub process_noise_position: f64,
    pub process_noise_velocity: f64,
    /// Velocity process noise whatever the distance, m²/s³: a near ball (in a
    /// team mate's grabber, say) accelerates as much as a far one.
    pub process_noise_velocity_floor: f64,
    /// Below `rest_speed` (m/s, the filter's own velocity) the ball lies
    /// still and nothing but a kick, which the hard deviation handles, moves
    /// it: the process noise shrinks by `rest_process_noise_scale`.
    pub rest_speed: f64,
    pub rest_process_noise_scale: f64,
    /// Velocity standard deviation of a fresh track, m/s.
    pub initial_velocity_std: f64,
    /// Candidates farther than this from the prediction are ignored, m.
    pub gate: f64,
    /// Unseen this long, the ball is no longer visible, s.
    pub lost_after: f64,
    pub hard_deviation: HardDeviationParams,
    /// On a hard deviation the position variance reopens to
    /// `deviation_position_variance` σ(d)², so the estimate catches up with
    /// the new path at once instead of overshooting along the old one. On a
    /// kick, a hard deviation whose residual is at least
    /// `deviation_reopen_residual` (m), the velocity uncertainty reopens too,
    /// to `deviation_velocity_std` (m/s), so the filter learns the new
    /// velocity instead of lagging behind the ball. Milder deviations leave
    /// the velocity to the thesis' slow filter; zeros turn either off.
    pub deviation_velocity_std: f64,
    pub deviation_reopen_residual: f64,
    pub deviation_position_variance: f64,
    pub regression: VelocityRegressionParams,
}

/// Stage 6, obstacles (thesis §4.5): one section per algorithm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleParams {
    /// Measurement noise σ(d) of the border points (thesis eq. 4.3).
    pub noise_poly: NoiseModel,
    pub builder: ObstacleBuilderParams,
    pub selection: ObstacleSelectionParams,
    pub identification: TeammateIdentificationParams,
    pub tracking: ObstacleTrackerParams,
    pub shared: SharedObstacleParams,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GameStateParams {
    /// A set piece is taken once the ball moved this far, m.
    pub ball_moved_distance: f64,
    /// The opponents' set piece becomes free play after this long anyway, s.
    pub set_piece_timeout: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrategyParams {
    /// Distance kept from the ball at the opponents' set pieces, m.
    pub keep_out: f64,
    /// Margin from the lines for strategic positions, m.
    pub field_margin: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoleParams {
    pub goalie_id: u8,
    /// The current striker counts as this much nearer the ball, m, so that
    /// the role does not flicker between two robots.
    pub striker_hysteresis: f64,
    /// Below this localization quality the robot plays without its pose (StrikerDummy, KickoffKick).
    pub min_localization_quality: f32,
    /// After a set-piece pass, the chosen receiver is the striker for this long unless it gets the ball sooner, s.
    pub pass_window: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviourParams {
    /// Speed per metre of position error, 1/s.
    pub position_gain: f64,
    /// Turn rate per radian of heading error, 1/s.
    pub heading_gain: f64,
    /// Fraction of the league speed limit used when dribbling.
    pub dribble_speed_fraction: f64,
    /// Turn rate limit while holding the ball, rad/s.
    pub dribble_max_turn: f64,
    /// The approach point lies this far behind the ball, m.
    pub approach_distance: f64,
    /// Shoot when this near the opponent goal, m.
    pub kick_distance: f64,
    pub kick_speed: f64,
    /// Shoot only when aimed within this of the goal, rad.
    pub kick_alignment: f64,
    /// Obstacles nearer than this push the path aside, m.
    pub avoid_distance: f64,
    pub avoid_gain: f64,
    /// The goalkeeper stands this far in front of its goal line, m.
    pub goalie_line_offset: f64,
    /// The goalkeeper clears a ball this deep in its penalty area, m.
    pub goalie_clear_distance: f64,
    /// Speed per metre of error when the goalkeeper runs to a lob's crossing, 1/s.
    pub goalie_intercept_gain: f64,
    /// Lobbed shots aim to cross the goal line with the ball's bottom this high, m (Table 6.1: under the bar).
    pub shot_height: f64,
}

impl AgentParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: AgentParams = parse_toml(text, source_name)?;
        p.localization.validate(source_name)?;
        if p.team.share_period <= 0.0 {
            return Err(invalid(source_name, "team.share_period must be positive"));
        }
        let t = &p.airborne.trajectory;
        if t.history < 2 || t.init_points < 2 || t.init_points > t.history {
            return Err(invalid(source_name, "airborne.trajectory needs 2 <= init_points <= history"));
        }
        Ok(p)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn agent_params() -> AgentParams {
        AgentParams::from_toml(include_str!("../../assets/agent/msl.toml"), "msl.toml").unwrap()
    }

    #[test]
    fn shipped_agent_config_loads() {
        let p = agent_params();
        assert_eq!(p.roles.goalie_id, 1);
    }
}
