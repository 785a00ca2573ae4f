//! Fuzz entry points for the agent's file parsers (issue 8, "Fuzzing"): the
//! league profile, the agent parameters, the robot (body) model, slot
//! behaviours, and every other config file a team edits. The cargo-fuzz targets in `fuzz/` call these, and a stable
//! test replays the kept corpus through them.
//!
//! Each entry returns normally for every input: a bad file must be a
//! [`ConfigError`](crate::config::ConfigError). What parses is then used the
//! way the agent uses it, so a file that passes validation but breaks its
//! user is found too.

use crate::humanoid::body_model::BodyModel;
use crate::humanoid::kinematics::{JointAngles, forward_kinematics};
use crate::humanoid::slot_behaviour::{SlotBehaviour, SlotPlayer};
use crate::league::LeagueProfile;
use crate::params::AgentParams;

/// A fuzz target: its name (also the corpus folder `fuzz/corpus/<name>/`)
/// and its entry point.
#[derive(Clone, Copy)]
pub struct Target {
    pub name: &'static str,
    pub run: fn(&[u8]),
}

/// Every target of this crate.
pub const TARGETS: &[Target] = &[
    Target { name: "league_profile", run: league_profile },
    Target { name: "agent_params", run: agent_params },
    Target { name: "body_model", run: body_model },
    Target { name: "slot_behaviour", run: slot_behaviour },
];

/// A shipped config file (its path in the repository) and whether a text
/// parses as that kind of file.
pub type ConfigParser = (&'static str, fn(&str) -> bool);

/// The other config files of this crate a team edits, each with the shipped
/// file that seeds it. With the simulator's file first, they make the
/// `agent_configs` target (`touchline_sim::fuzzing`): one target for them
/// all, the first input byte picking the parser, so that the fuzzer learns
/// each grammar from its seed.
pub const AGENT_CONFIGS: &[ConfigParser] = &[
    ("assets/formations/msl.toml", |t| crate::play::formation::Formation::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/kick/robot1.toml", |t| crate::kick::kick_power::KickTable::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/kick/kick_power.toml", |t| crate::kick::kick_power::KickPowerParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/agent/actions.toml", |t| crate::motion::actions::ActionsConfig::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/agent/mov2d.toml", |t| crate::motion::mov2d::Mov2dParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/agent/walk.toml", |t| crate::motion::walk_primitives::WalkConfig::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/agent/spl.toml", |t| crate::humanoid::spl_agent::SplAgentParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/agent/cursor.toml", |t| crate::remote::cursor::CursorParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/agent/humanoid_remote.toml", |t| {
        crate::humanoid::humanoid_remote::HumanoidRemoteParams::from_toml(t, "fuzz.toml").is_ok()
    }),
    ("assets/agent/message_budget.toml", |t| {
        crate::humanoid::message_budget::MessageBudgetParams::from_toml(t, "fuzz.toml").is_ok()
    }),
    ("assets/robot/camera.toml", |t| crate::humanoid::projection::CameraParams::from_toml(t, "fuzz.toml").is_ok()),
];

/// For the tests of a dispatching target (`table` behind `entry`): each
/// shipped file of the repository parses, and passes through `entry` behind
/// its dispatch byte. With `TOUCHLINE_WRITE_CORPUS=<dir>` set, those seeds
/// are written to `<dir>/<target>/seed-<k>`.
pub fn check_dispatch_seeds(target: &str, table: &[ConfigParser], entry: fn(&[u8])) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::env::var("TOUCHLINE_WRITE_CORPUS").ok().map(|d| std::path::Path::new(&d).join(target));
    for (k, (path, parses)) in table.iter().enumerate() {
        let text = std::fs::read_to_string(root.join(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(parses(&text), "{path} does not parse");
        let seed = [&[k as u8][..], text.as_bytes()].concat();
        entry(&seed);
        if let Some(dir) = &out {
            std::fs::create_dir_all(dir).expect("the corpus folder");
            std::fs::write(dir.join(format!("seed-{k}")), &seed).expect("a seed file");
        }
    }
}

/// Config files are text: bytes that are not UTF-8 never reach a parser
/// (the callers read files with `read_to_string`).
pub fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// A league profile (`assets/leagues/*.toml`).
pub fn league_profile(data: &[u8]) {
    if let Some(t) = text(data) {
        let _ = LeagueProfile::from_toml(t, "fuzz.toml");
    }
}

/// The agent parameters (`assets/agent/msl.toml`).
pub fn agent_params(data: &[u8]) {
    if let Some(t) = text(data) {
        let _ = AgentParams::from_toml(t, "fuzz.toml");
    }
}

/// A robot model (`assets/robot/nao.toml`): what validates must give a
/// forward kinematics at rest and at every joint's limits.
pub fn body_model(data: &[u8]) {
    let Some(t) = text(data) else { return };
    let Ok(model) = BodyModel::from_toml(t, "fuzz.toml") else { return };
    let _ = model.total_mass();
    let _ = forward_kinematics(&model, &JointAngles::zeros(&model));
    for limit in [|j: &crate::humanoid::body_model::Joint| j.min, |j: &crate::humanoid::body_model::Joint| j.max] {
        let angles: Vec<f64> = model.joints().iter().map(limit).collect();
        if let Ok(a) = JointAngles::from_vec(&model, angles) {
            let _ = forward_kinematics(&model, &a);
        }
    }
}

/// A slot behaviour (`assets/slot_behaviours/*.toml`) against the built-in
/// NAO model, played from rest to its end.
pub fn slot_behaviour(data: &[u8]) {
    let Some(t) = text(data) else { return };
    // Parsed once: the target measures the slot file's parser, not the model's.
    static MODEL: std::sync::OnceLock<BodyModel> = std::sync::OnceLock::new();
    let model = MODEL.get_or_init(BodyModel::builtin_nao);
    let Ok(b) = SlotBehaviour::from_toml(t, "fuzz.toml", model) else { return };
    // A body at rest within its limits, as a real one always is.
    let rest: Vec<f64> = model.joints().iter().map(|j| 0.0f64.clamp(j.min, j.max)).collect();
    let Ok(rest) = JointAngles::from_vec(model, rest) else { return };
    let player = SlotPlayer::start(&b, model, &rest, 0.0);
    let end = b.duration_s();
    for k in 0..=8 {
        let targets = player.targets(end * f64::from(k) / 8.0);
        assert!(targets.joints.check_limits(model).is_ok(), "slot targets stay within the joint limits");
    }
    let _ = b.to_toml();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_files_pass_through_every_entry() {
        league_profile(include_bytes!("../../assets/leagues/msl.toml"));
        agent_params(include_bytes!("../../assets/agent/msl.toml"));
        body_model(include_bytes!("../../assets/robot/nao.toml"));
        slot_behaviour(include_bytes!("../../assets/slot_behaviours/kick_left.toml"));
    }

    #[test]
    fn non_utf8_is_refused_before_parsing() {
        assert!(text(&[0xFF, 0xFE]).is_none());
        assert_eq!(text(b"a = 1"), Some("a = 1"));
    }
}
