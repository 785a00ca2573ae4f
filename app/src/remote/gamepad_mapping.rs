//! What a gamepad asks of the cursors, with no device in sight: a
//! [`PadState`] (normalised axes, held buttons, whether a pad is there) and
//! the operator's [`GamepadMapping`] become the MSL cursor's wheel demand or
//! the SPL cursor's walk, and one-shot kicks, passes and slot behaviours.
//!
//! Safety first: nothing moves unless the dead-man trigger is held, its
//! release stops at once, and a pad that goes away (or is swapped) stops the
//! robot once and stays inert until the trigger is pressed afresh on a
//! connected pad — a pad found with the trigger already held (a stuck
//! trigger, a pad lying on it) does not drive. [`PadDriver`] keeps that
//! state; [`Learner`] binds a role to what the operator does next on the pad.
//! The mapping: `assets/station/gamepad.toml`, saved beside the GUI settings.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

pub const BUILTIN_GAMEPAD: &str = include_str!("../../../assets/station/gamepad.toml");
/// The operator's mapping file, beside the GUI settings file.
pub const GAMEPAD_FILE: &str = "gamepad.toml";
/// Linux's largest absolute-axis and key codes (linux/input-event-codes.h).
pub const ABS_MAX: u16 = 0x3f;
pub const KEY_MAX: u16 = 0x2ff;

/// One look at the pad.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PadState {
    pub connected: bool,
    /// Counts the pads opened: a pad re-plugged or swapped is a new session.
    pub session: u64,
    /// Axis readings by evdev ABS code, −1..1.
    pub axes: BTreeMap<u16, f64>,
    /// Held buttons by evdev KEY/BTN code.
    pub buttons: BTreeSet<u16>,
}

impl PadState {
    pub fn axis(&self, code: u16) -> f64 {
        self.axes.get(&code).copied().unwrap_or(0.0)
    }
}

/// One demand read from one axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisMap {
    pub code: u16,
    #[serde(default)]
    pub invert: bool,
}

/// The dead-man: a button, or an analog trigger held past `above`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Trigger {
    Button(u16),
    Axis { code: u16, above: f64 },
}

impl Trigger {
    pub fn held(&self, pad: &PadState) -> bool {
        pad.connected
            && match *self {
                Trigger::Button(b) => pad.buttons.contains(&b),
                Trigger::Axis { code, above } => pad.axes.get(&code).is_some_and(|v| *v > above),
            }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceParams {
    /// With no pad open, /dev/input is scanned this often, s.
    pub rescan_s: f64,
    /// The reader waits this long for events before it looks round, s.
    pub poll_s: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MslMapping {
    /// Full deflection asks for this share of the panel's largest speeds.
    pub full_stick: f64,
    pub vx: AxisMap,
    pub vy: AxisMap,
    pub omega: AxisMap,
    pub kick: u16,
    pub pass: u16,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplMapping {
    /// Full deflection asks for this share of the walk's largest step.
    pub full_stick: f64,
    pub forward: AxisMap,
    pub sideways: AxisMap,
    pub turn: AxisMap,
    /// `slots[k]` plays the panel's k-th slot button; 0 leaves it unbound.
    pub slots: Vec<u16>,
}

/// `assets/station/gamepad.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GamepadMapping {
    /// Stick readings within this share of full deflection count as zero.
    pub dead_zone: f64,
    /// "Set" takes an axis that moved at least this far (of the −1..1 range).
    pub learn_threshold: f64,
    /// While a pad is connected the panel looks at it this often, s.
    pub repaint_s: f64,
    pub deadman: Trigger,
    pub device: DeviceParams,
    pub msl: MslMapping,
    pub spl: SplMapping,
}

impl GamepadMapping {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let m: Self = parse_toml(text, source_name)?;
        m.validate().map_err(|e| invalid(source_name, e))?;
        Ok(m)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_GAMEPAD, "assets/station/gamepad.toml").expect("the built-in gamepad.toml is valid")
    }

    pub fn validate(&self) -> Result<(), String> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(self.dead_zone.is_finite() && (0.0..1.0).contains(&self.dead_zone)) {
            return Err("dead_zone must be at least 0 and below 1".into());
        }
        if !(positive(self.learn_threshold) && self.learn_threshold <= 2.0) {
            return Err("learn_threshold must be positive and at most 2 (the whole −1..1 range)".into());
        }
        if !(positive(self.repaint_s) && positive(self.device.rescan_s) && positive(self.device.poll_s)) {
            return Err("repaint_s, device.rescan_s and device.poll_s must be positive".into());
        }
        for (name, share) in [("msl", self.msl.full_stick), ("spl", self.spl.full_stick)] {
            if !(positive(share) && share <= 1.0) {
                return Err(format!("{name}.full_stick must be positive and at most 1"));
            }
        }
        let axes = [self.msl.vx, self.msl.vy, self.msl.omega, self.spl.forward, self.spl.sideways, self.spl.turn];
        if axes.iter().any(|a| a.code > ABS_MAX) {
            return Err(format!("axis codes are at most {ABS_MAX}"));
        }
        let mut actions = vec![self.msl.kick, self.msl.pass];
        actions.extend(self.spl.slots.iter().copied().filter(|&b| b != 0));
        if actions.iter().any(|&b| b > KEY_MAX) {
            return Err(format!("button codes are at most {KEY_MAX}"));
        }
        if self.msl.kick == self.msl.pass {
            return Err("msl.kick and msl.pass need two buttons".into());
        }
        match self.deadman {
            Trigger::Button(b) if b > KEY_MAX => return Err(format!("button codes are at most {KEY_MAX}")),
            Trigger::Button(b) if actions.contains(&b) => {
                return Err(format!("the dead-man {} also kicks, passes or plays a slot", button_name(b)));
            }
            Trigger::Axis { code, above } if code > ABS_MAX || !(above.is_finite() && above.abs() < 1.0) => {
                return Err("the dead-man axis needs a code of an axis and `above` within −1..1".into());
            }
            _ => {}
        }
        Ok(())
    }

    /// The file text: what "Save mapping" writes.
    pub fn to_toml(&self) -> Result<String, String> {
        let body = toml::to_string(self).map_err(|e| e.to_string())?;
        Ok(format!(
            "# The gamepad mapping of both cursor panels (app/src/remote/gamepad_mapping.rs; defaults and\n\
             # comments in assets/station/gamepad.toml). Codes are Linux evdev codes.\n{body}"
        ))
    }

    /// One axis with the dead zone taken out (the rest rescaled to reach 1) and inverted as mapped.
    pub fn stick(&self, pad: &PadState, a: AxisMap) -> f64 {
        let v = dead_zone(pad.axis(a.code), self.dead_zone);
        // 0 − v, not −v: an inverted resting stick reads 0, not −0.
        if a.invert { 0.0 - v } else { v }
    }
}

/// `v` (−1..1) with |v| < `zone` as zero and the rest rescaled, so the demand starts from zero.
pub fn dead_zone(v: f64, zone: f64) -> f64 {
    let v = if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 };
    if v.abs() <= zone { 0.0 } else { v.signum() * (v.abs() - zone) / (1.0 - zone) }
}

/// `gamepad.toml` in the folder of the GUI settings file `settings`.
pub fn mapping_path(settings: &Path) -> PathBuf {
    settings.with_file_name(GAMEPAD_FILE)
}

/// The mapping saved at `path`; the built-in one while there is none.
pub fn load_mapping(path: &Path) -> Result<GamepadMapping, String> {
    match std::fs::read_to_string(path) {
        Ok(text) => GamepadMapping::from_toml(&text, &path.display().to_string()).map_err(|e| e.to_string()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(GamepadMapping::builtin()),
        Err(e) => Err(format!("cannot read {}: {e}", path.display())),
    }
}

/// Writes `m` to `path`, aside and renamed so a crash keeps the old file.
pub fn save_mapping(path: &Path, m: &GamepadMapping) -> Result<(), String> {
    m.validate()?;
    let text = m.to_toml()?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let aside = path.with_extension("toml.new");
    std::fs::write(&aside, text).map_err(|e| format!("cannot write {}: {e}", aside.display()))?;
    std::fs::rename(&aside, path).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The MSL demand: fractions of the panel's largest speeds (vx forward, vy left, ω counter-clockwise).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wheels {
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
}

/// The SPL demand: fractions of the walk's largest step, −1..1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Walk {
    pub forward: f64,
    pub sideways: f64,
    pub turn: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopCause {
    /// The dead-man was let go: stand still, the panel keeps the robot.
    Released,
    /// The pad went away (or another took its place): stop once, then silence.
    Unplugged,
}

/// What the pad does to the panel's motion this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PadMotion<D> {
    /// The pad is not driving: the panel's own controls rule.
    Idle,
    Drive(D),
    /// Zero motion now, once.
    Stop(StopCause),
}

#[derive(Clone, Debug, PartialEq)]
pub struct MslStep {
    pub motion: PadMotion<Wheels>,
    pub kick: bool,
    pub pass: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SplStep {
    pub motion: PadMotion<Walk>,
    /// The panel's slot buttons pressed this frame.
    pub slots: Vec<usize>,
}

/// The dead-man as the UI shows it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DeadMan {
    #[default]
    NoPad,
    Released,
    /// Held: the pad drives.
    Driving,
    /// Held since before the pad was found or came back: release and press again.
    Rearm,
}

/// One panel's dead-man and button edges across frames.
#[derive(Clone, Debug, Default)]
pub struct PadDriver {
    engaged: bool,
    /// The dead-man was seen released on this pad session, so a press counts.
    armed: bool,
    session: Option<u64>,
    before: BTreeSet<u16>,
    state: DeadMan,
}

impl PadDriver {
    pub fn state(&self) -> DeadMan {
        self.state
    }

    /// The gate and the buttons newly pressed (only while it drives).
    fn gate(&mut self, pad: &PadState, map: &GamepadMapping) -> (Option<StopCause>, bool, BTreeSet<u16>) {
        let fresh = !pad.connected || self.session != Some(pad.session);
        let pressed: BTreeSet<u16> =
            if fresh { BTreeSet::new() } else { pad.buttons.difference(&self.before).copied().collect() };
        if fresh {
            self.armed = false;
        }
        self.session = pad.connected.then_some(pad.session);
        self.before = if pad.connected { pad.buttons.clone() } else { BTreeSet::new() };
        let held = map.deadman.held(pad);
        if pad.connected && !held {
            self.armed = true;
        }
        let was = self.engaged;
        self.engaged = held && self.armed;
        self.state = match (pad.connected, held, self.engaged) {
            (false, _, _) => DeadMan::NoPad,
            (_, _, true) => DeadMan::Driving,
            (_, true, false) => DeadMan::Rearm,
            _ => DeadMan::Released,
        };
        let stop = (was && !self.engaged).then_some(if fresh { StopCause::Unplugged } else { StopCause::Released });
        let pressed = if self.engaged { pressed } else { BTreeSet::new() };
        (stop, self.engaged, pressed)
    }

    fn motion<D>(stop: Option<StopCause>, engaged: bool, demand: impl FnOnce() -> D) -> PadMotion<D> {
        match (stop, engaged) {
            (Some(cause), _) => PadMotion::Stop(cause),
            (None, true) => PadMotion::Drive(demand()),
            (None, false) => PadMotion::Idle,
        }
    }

    pub fn msl(&mut self, pad: &PadState, map: &GamepadMapping) -> MslStep {
        let (stop, engaged, pressed) = self.gate(pad, map);
        let m = &map.msl;
        let motion = Self::motion(stop, engaged, || Wheels {
            vx: m.full_stick * map.stick(pad, m.vx),
            vy: m.full_stick * map.stick(pad, m.vy),
            omega: m.full_stick * map.stick(pad, m.omega),
        });
        MslStep { motion, kick: pressed.contains(&m.kick), pass: pressed.contains(&m.pass) }
    }

    pub fn spl(&mut self, pad: &PadState, map: &GamepadMapping) -> SplStep {
        let (stop, engaged, pressed) = self.gate(pad, map);
        let m = &map.spl;
        let motion = Self::motion(stop, engaged, || Walk {
            forward: m.full_stick * map.stick(pad, m.forward),
            sideways: m.full_stick * map.stick(pad, m.sideways),
            turn: m.full_stick * map.stick(pad, m.turn),
        });
        let slots = m.slots.iter().enumerate().filter(|(_, b)| **b != 0 && pressed.contains(b)).map(|(k, _)| k);
        SplStep { motion, slots: slots.collect() }
    }
}

/// What "Set" binds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    DeadMan,
    MslVx,
    MslVy,
    MslOmega,
    MslKick,
    MslPass,
    SplForward,
    SplSideways,
    SplTurn,
    /// The panel's k-th slot button.
    SplSlot(usize),
}

impl Role {
    pub const MSL: [Role; 6] = [Role::DeadMan, Role::MslVx, Role::MslVy, Role::MslOmega, Role::MslKick, Role::MslPass];
    pub const SPL_MOTION: [Role; 4] = [Role::DeadMan, Role::SplForward, Role::SplSideways, Role::SplTurn];

    /// The role's axis in `m`, for roles that read one.
    pub fn axis_mut(self, m: &mut GamepadMapping) -> Option<&mut AxisMap> {
        Some(match self {
            Role::MslVx => &mut m.msl.vx,
            Role::MslVy => &mut m.msl.vy,
            Role::MslOmega => &mut m.msl.omega,
            Role::SplForward => &mut m.spl.forward,
            Role::SplSideways => &mut m.spl.sideways,
            Role::SplTurn => &mut m.spl.turn,
            _ => return None,
        })
    }

    /// The role's axis, for roles that read one.
    pub fn axis(self, m: &GamepadMapping) -> Option<AxisMap> {
        self.axis_mut(&mut m.clone()).copied()
    }

    /// What the operator does on the pad after "Set".
    pub fn prompt(self) -> &'static str {
        match self {
            Role::DeadMan => "press the dead-man button or pull the trigger",
            Role::MslVx | Role::SplForward => "push the stick forward",
            Role::MslVy | Role::SplSideways => "push the stick left",
            Role::MslOmega | Role::SplTurn => "push the stick to turn left",
            _ => "press the button",
        }
    }

    /// What the role is bound to now.
    pub fn binding(self, m: &GamepadMapping) -> String {
        if let Some(a) = self.axis(m) {
            return format!("{}{}", axis_name(a.code), if a.invert { " inverted" } else { "" });
        }
        match self {
            Role::DeadMan => match m.deadman {
                Trigger::Button(b) => button_name(b),
                Trigger::Axis { code, above } => format!("{} > {above:+.2}", axis_name(code)),
            },
            Role::MslKick => button_name(m.msl.kick),
            Role::MslPass => button_name(m.msl.pass),
            Role::SplSlot(k) => m.spl.slots.get(k).filter(|b| **b != 0).map_or("unbound".into(), |b| button_name(*b)),
            _ => unreachable!("axis roles answered above"),
        }
    }

    fn bind_button(self, m: &mut GamepadMapping, b: u16) {
        match self {
            Role::DeadMan => m.deadman = Trigger::Button(b),
            Role::MslKick => m.msl.kick = b,
            Role::MslPass => m.msl.pass = b,
            Role::SplSlot(k) => {
                if m.spl.slots.len() <= k {
                    m.spl.slots.resize(k + 1, 0);
                }
                m.spl.slots[k] = b;
            }
            _ => {}
        }
    }
}

/// Binds one role to what the operator does next on the pad.
#[derive(Clone, Debug)]
pub struct Learner {
    pub role: Role,
    baseline: PadState,
}

impl Learner {
    pub fn new(role: Role, pad: &PadState) -> Self {
        Self { role, baseline: pad.clone() }
    }

    /// Binds the role in `m` once the pad shows a new press or an axis moved by the
    /// learn threshold since "Set": `Some(Ok(binding))`, or `Some(Err(why))` (and `m`
    /// unchanged) when the result would be invalid; `None` while waiting.
    pub fn observe(&mut self, pad: &PadState, m: &mut GamepadMapping) -> Option<Result<String, String>> {
        if !pad.connected {
            return None;
        }
        if !self.baseline.connected || self.baseline.session != pad.session {
            self.baseline = pad.clone();
            return None;
        }
        // A button held at "Set" counts once released and pressed again.
        self.baseline.buttons.retain(|b| pad.buttons.contains(b));
        let press = pad.buttons.difference(&self.baseline.buttons).next().copied();
        let moved = pad
            .axes
            .iter()
            .map(|(&code, &v)| (code, v, v - self.baseline.axis(code)))
            .filter(|(_, _, d)| d.abs() >= m.learn_threshold)
            .max_by(|a, b| a.2.abs().total_cmp(&b.2.abs()));
        let mut next = m.clone();
        if let Some(axis) = self.role.axis_mut(&mut next) {
            let (code, _, delta) = moved?;
            *axis = AxisMap { code, invert: delta < 0.0 };
        } else if let Some(b) = press {
            self.role.bind_button(&mut next, b);
        } else if self.role == Role::DeadMan {
            let (code, v, _) = moved.filter(|(_, _, d)| *d > 0.0)?;
            let above = (self.baseline.axis(code) + v) / 2.0;
            next.deadman = Trigger::Axis { code, above };
        } else {
            return None;
        }
        Some(match next.validate() {
            Ok(()) => {
                *m = next;
                Ok(self.role.binding(m))
            }
            Err(e) => Err(e),
        })
    }
}

/// Linux's name of an absolute axis.
pub fn axis_name(code: u16) -> String {
    const NAMES: [&str; 12] = [
        "ABS_X",
        "ABS_Y",
        "ABS_Z",
        "ABS_RX",
        "ABS_RY",
        "ABS_RZ",
        "ABS_THROTTLE",
        "ABS_RUDDER",
        "ABS_WHEEL",
        "ABS_GAS",
        "ABS_BRAKE",
        "",
    ];
    const HAT0X: u16 = 0x10;
    match code {
        c if usize::from(c) < NAMES.len() && !NAMES[usize::from(c)].is_empty() => NAMES[usize::from(c)].into(),
        c if (HAT0X..HAT0X + 8).contains(&c) => {
            let k = c - HAT0X;
            format!("ABS_HAT{}{}", k / 2, if k.is_multiple_of(2) { "X" } else { "Y" })
        }
        c => format!("axis {c}"),
    }
}

/// Linux's name of a button.
pub fn button_name(code: u16) -> String {
    const GAMEPAD: u16 = 0x130;
    const NAMES: [&str; 15] = [
        "BTN_SOUTH",
        "BTN_EAST",
        "BTN_C",
        "BTN_NORTH",
        "BTN_WEST",
        "BTN_Z",
        "BTN_TL",
        "BTN_TR",
        "BTN_TL2",
        "BTN_TR2",
        "BTN_SELECT",
        "BTN_START",
        "BTN_MODE",
        "BTN_THUMBL",
        "BTN_THUMBR",
    ];
    const JOYSTICK: u16 = 0x120;
    const DPAD: u16 = 0x220;
    const DPAD_NAMES: [&str; 4] = ["BTN_DPAD_UP", "BTN_DPAD_DOWN", "BTN_DPAD_LEFT", "BTN_DPAD_RIGHT"];
    match code {
        c if (GAMEPAD..GAMEPAD + NAMES.len() as u16).contains(&c) => NAMES[usize::from(c - GAMEPAD)].into(),
        c if (JOYSTICK..GAMEPAD).contains(&c) => format!("BTN_JOYSTICK+{}", c - JOYSTICK),
        c if (DPAD..DPAD + DPAD_NAMES.len() as u16).contains(&c) => DPAD_NAMES[usize::from(c - DPAD)].into(),
        c => format!("button {c}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: u16 = 304;
    const B: u16 = 305;
    const LB: u16 = 310;

    fn pad(session: u64, axes: &[(u16, f64)], buttons: &[u16]) -> PadState {
        PadState {
            connected: true,
            session,
            axes: axes.iter().copied().collect(),
            buttons: buttons.iter().copied().collect(),
        }
    }

    fn unplugged() -> PadState {
        PadState::default()
    }

    /// Left stick fully up (ABS_Y −1), which the default maps to forward.
    const UP: (u16, f64) = (1, -1.0);

    #[test]
    fn no_motion_without_the_dead_man_and_its_release_stops_at_once() {
        let m = GamepadMapping::builtin();
        let mut d = PadDriver::default();
        let s = d.msl(&pad(1, &[UP], &[]), &m);
        assert_eq!(s.motion, PadMotion::Idle, "stick alone does nothing");
        assert_eq!(d.state(), DeadMan::Released);
        let s = d.msl(&pad(1, &[UP], &[LB]), &m);
        assert_eq!(s.motion, PadMotion::Drive(Wheels { vx: m.msl.full_stick, vy: 0.0, omega: 0.0 }));
        assert_eq!(d.state(), DeadMan::Driving);
        let s = d.msl(&pad(1, &[UP], &[]), &m);
        assert_eq!(s.motion, PadMotion::Stop(StopCause::Released), "release stops at once, stick still pushed");
        assert_eq!(d.msl(&pad(1, &[UP], &[]), &m).motion, PadMotion::Idle, "once");
        let w = d.spl(&pad(1, &[UP], &[LB]), &m);
        assert_eq!(w.motion, PadMotion::Drive(Walk { forward: 1.0, sideways: 0.0, turn: 0.0 }));
    }

    #[test]
    fn unplugging_while_driving_stops_once_then_nothing_until_a_fresh_press() {
        let m = GamepadMapping::builtin();
        let mut d = PadDriver::default();
        d.spl(&pad(1, &[], &[]), &m);
        assert!(matches!(d.spl(&pad(1, &[UP], &[LB]), &m).motion, PadMotion::Drive(_)));
        assert_eq!(d.spl(&unplugged(), &m).motion, PadMotion::Stop(StopCause::Unplugged));
        for _ in 0..3 {
            assert_eq!(d.spl(&unplugged(), &m).motion, PadMotion::Idle);
        }
        // Back (a new session) with the trigger still held: it does not drive.
        assert_eq!(d.spl(&pad(2, &[UP], &[LB]), &m).motion, PadMotion::Idle);
        assert_eq!(d.state(), DeadMan::Rearm);
        assert_eq!(d.spl(&pad(2, &[UP], &[]), &m).motion, PadMotion::Idle);
        assert!(matches!(d.spl(&pad(2, &[UP], &[LB]), &m).motion, PadMotion::Drive(_)), "a fresh press drives");
        // Swapped for another pad between two looks: the same as an unplug.
        assert_eq!(d.spl(&pad(3, &[UP], &[LB]), &m).motion, PadMotion::Stop(StopCause::Unplugged));
        // A pad found with the trigger held at start-up does not drive either.
        let mut d = PadDriver::default();
        assert_eq!(d.msl(&pad(1, &[UP], &[LB]), &m).motion, PadMotion::Idle);
    }

    #[test]
    fn the_dead_zone_zeroes_small_readings_and_rescales_the_rest() {
        let mut m = GamepadMapping::builtin();
        m.dead_zone = 0.2;
        assert_eq!(dead_zone(0.19, 0.2), 0.0);
        assert_eq!(dead_zone(-0.2, 0.2), 0.0);
        assert!((dead_zone(0.6, 0.2) - 0.5).abs() < 1e-12);
        assert_eq!(dead_zone(-1.0, 0.2), -1.0);
        assert_eq!(dead_zone(f64::NAN, 0.2), 0.0);
        let mut d = PadDriver::default();
        d.msl(&pad(1, &[], &[]), &m);
        let s = d.msl(&pad(1, &[(1, -0.1), (0, 0.15), (3, 0.05)], &[LB]), &m);
        assert_eq!(s.motion, PadMotion::Drive(Wheels::default()), "a resting stick that drifts stays still");
    }

    #[test]
    fn inversion_flips_an_axis() {
        let mut m = GamepadMapping::builtin();
        let p = pad(1, &[(1, -1.0)], &[]);
        assert_eq!(m.stick(&p, m.msl.vx), 1.0);
        m.msl.vx.invert = false;
        assert_eq!(m.stick(&p, m.msl.vx), -1.0);
    }

    #[test]
    fn a_held_kick_button_kicks_once_and_only_with_the_dead_man() {
        let m = GamepadMapping::builtin();
        let mut d = PadDriver::default();
        d.msl(&pad(1, &[], &[]), &m);
        assert!(!d.msl(&pad(1, &[], &[A]), &m).kick, "no dead-man, no kick");
        d.msl(&pad(1, &[], &[]), &m);
        d.msl(&pad(1, &[], &[LB]), &m);
        let kicks: Vec<bool> = (0..5).map(|_| d.msl(&pad(1, &[], &[LB, A]), &m).kick).collect();
        assert_eq!(kicks, [true, false, false, false, false]);
        assert!(!d.msl(&pad(1, &[], &[LB]), &m).kick);
        let s = d.msl(&pad(1, &[], &[LB, A, B]), &m);
        assert!(s.kick && s.pass);
        let mut d = PadDriver::default();
        d.spl(&pad(1, &[], &[]), &m);
        assert_eq!(d.spl(&pad(1, &[], &[LB, B]), &m).slots, [1]);
        assert!(d.spl(&pad(1, &[], &[LB, B]), &m).slots.is_empty());
    }

    #[test]
    fn an_analog_trigger_can_be_the_dead_man() {
        let mut m = GamepadMapping::builtin();
        m.deadman = Trigger::Axis { code: 2, above: 0.0 };
        let mut d = PadDriver::default();
        d.msl(&pad(1, &[(2, -1.0)], &[]), &m);
        assert!(matches!(d.msl(&pad(1, &[(2, 0.8), UP], &[]), &m).motion, PadMotion::Drive(_)));
        assert_eq!(d.msl(&pad(1, &[(2, -0.2), UP], &[]), &m).motion, PadMotion::Stop(StopCause::Released));
    }

    #[test]
    fn the_mapping_round_trips_through_toml_and_bad_ones_are_refused() {
        let mut m = GamepadMapping::builtin();
        m.deadman = Trigger::Axis { code: 5, above: 0.25 };
        m.msl.omega = AxisMap { code: 4, invert: false };
        m.spl.slots = vec![0, 308];
        let text = m.to_toml().unwrap();
        assert_eq!(GamepadMapping::from_toml(&text, "g.toml").unwrap(), m);
        let dir = std::env::temp_dir().join(format!("touchline-gamepad-{}", std::process::id()));
        let path = mapping_path(&dir.join("gui.toml"));
        assert_eq!(path, dir.join("gamepad.toml"));
        assert_eq!(load_mapping(&path).unwrap(), GamepadMapping::builtin(), "no file: the built-in one");
        save_mapping(&path, &m).unwrap();
        assert_eq!(load_mapping(&path).unwrap(), m);
        std::fs::write(&path, BUILTIN_GAMEPAD.replace("dead_zone = 0.15", "dead_zone = 1.5")).unwrap();
        assert!(load_mapping(&path).unwrap_err().contains("dead_zone"));
        std::fs::write(&path, format!("{BUILTIN_GAMEPAD}\nsurprise = 1\n")).unwrap();
        assert!(load_mapping(&path).unwrap_err().contains("surprise"), "unknown keys are refused");
        std::fs::remove_dir_all(&dir).unwrap();
        let mut clash = GamepadMapping::builtin();
        clash.msl.kick = LB;
        assert!(clash.validate().unwrap_err().contains("dead-man"));
    }

    #[test]
    fn learning_binds_the_next_axis_moved_or_button_pressed() {
        let mut m = GamepadMapping::builtin();
        let rest = pad(1, &[(0, 0.0), (1, 0.0), (2, -1.0), (4, 0.0)], &[A]);
        let then = |axes: &[(u16, f64)], buttons: &[u16]| {
            let mut p = rest.clone();
            p.axes.extend(axes.iter().copied());
            p.buttons = buttons.iter().copied().collect();
            p
        };
        let mut l = Learner::new(Role::MslVx, &rest);
        assert_eq!(l.observe(&rest, &mut m), None);
        // The right stick pushed up a little, then all the way: ABS_RY, inverted.
        assert_eq!(l.observe(&then(&[(4, -0.3)], &[A]), &mut m), None, "below the threshold");
        assert!(l.observe(&then(&[(4, -0.9)], &[A]), &mut m).unwrap().is_ok());
        assert_eq!(m.msl.vx, AxisMap { code: 4, invert: true });
        // A button held at "Set" counts after a release; A kicks already, so pass clashes.
        let mut l = Learner::new(Role::MslPass, &rest);
        assert_eq!(l.observe(&rest, &mut m), None, "held since Set");
        assert_eq!(l.observe(&then(&[], &[]), &mut m), None);
        assert!(l.observe(&then(&[], &[A]), &mut m).unwrap().is_err(), "kick and pass on one button");
        assert_eq!(m.msl.pass, B, "unchanged");
        assert_eq!(l.observe(&then(&[], &[308]), &mut m), Some(Ok("BTN_WEST".into())));
        // The dead-man learns an analog trigger halfway between rest and pulled.
        let mut l = Learner::new(Role::DeadMan, &rest);
        assert_eq!(l.observe(&then(&[(2, -0.8)], &[A]), &mut m), None);
        assert!(l.observe(&then(&[(2, 1.0)], &[A]), &mut m).unwrap().is_ok());
        assert_eq!(m.deadman, Trigger::Axis { code: 2, above: 0.0 });
        let mut l = Learner::new(Role::SplSlot(3), &rest);
        assert_eq!(l.observe(&then(&[], &[A, 311]), &mut m), Some(Ok("BTN_TR".into())));
        assert_eq!(m.spl.slots, [A, B, 0, 311]);
        assert_eq!(Role::SplSlot(2).binding(&m), "unbound");
        // Waiting while the pad is away, and starting over on another pad.
        let mut l = Learner::new(Role::MslKick, &rest);
        assert_eq!(l.observe(&unplugged(), &mut m), None);
        assert_eq!(l.observe(&pad(2, &[], &[311]), &mut m), None, "a new pad: what it holds is the baseline");
        assert_eq!(l.observe(&pad(2, &[], &[311, 307]), &mut m), Some(Ok("BTN_NORTH".into())));
    }
}
