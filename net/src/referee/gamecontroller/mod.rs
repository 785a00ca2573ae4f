//! The GameController's packets (DESIGN.md "SPL GameController", "Humanoid
//! Soccer League", "GameController monitor side"): the control packet the
//! referee sends on UDP 3838, in the SPL's version 18 and the HSL's versions
//! 19 and 20, the return packet (version 4) each robot sends to 3939, and the
//! monitor's request and forwarded status messages ([`monitor`]).
//!
//! One [`ControlPacket`] serves every version. A field a version lacks is
//! `None` (`competition_phase` in the HSL, `stopped`, `warnings` and
//! `cautions` in v18), and an enumerated value names what that version's
//! header calls it: each wire enum lists its code per version, and a value a
//! version does not have can be neither decoded nor encoded in it. Decoding
//! is strict: the length for the version found, the header, the version and
//! every enumerated value and flag are checked, and a bad packet is an error
//! value, never a panic.

mod codec;
pub mod monitor;
#[cfg(test)]
mod tests;

use serde::{Deserialize, Serialize, Serializer};

pub use codec::{
    control_version, decode_control, decode_control_accepting, decode_return, encode_control, encode_return,
};

/// UDP port of the control packets.
pub const CONTROL_PORT: u16 = 3838;
/// UDP port of the robots' return packets.
pub const RETURN_PORT: u16 = 3939;
pub const CONTROL_HEADER: [u8; 4] = *b"RGme";
pub const RETURN_HEADER: [u8; 4] = *b"RGrt";
pub const RETURN_VERSION: u8 = 4;
pub const RETURN_LEN: usize = 32;
/// Robot slots per team in a control packet.
pub const MAX_PLAYERS: usize = 20;
/// `kickingTeam` on the wire when no team kicks.
pub const NO_KICKING_TEAM: u8 = 255;
/// Header, version byte: what every control packet starts with.
pub const CONTROL_PREFIX_LEN: usize = 5;

/// A control-packet version this build speaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GcVersion {
    /// The SPL's GameController3 (118 bytes).
    V18,
    /// The HSL GameController 6 (German Open 2026; 198 bytes).
    V19,
    /// The HSL GameController 7 (RoboCup 2026 on; 158 bytes).
    V20,
}

impl GcVersion {
    pub const ALL: [GcVersion; 3] = [GcVersion::V18, GcVersion::V19, GcVersion::V20];

    /// The version byte.
    pub fn number(self) -> u8 {
        match self {
            GcVersion::V18 => 18,
            GcVersion::V19 => 19,
            GcVersion::V20 => 20,
        }
    }

    pub fn from_number(n: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.number() == n)
    }

    /// Bytes of one robot slot.
    pub fn robot_info_len(self) -> usize {
        match self {
            GcVersion::V18 => 2,
            GcVersion::V19 => 4,
            GcVersion::V20 => 3,
        }
    }

    /// Bytes of one team.
    pub fn team_info_len(self) -> usize {
        TEAM_HEAD_LEN + MAX_PLAYERS * self.robot_info_len()
    }

    /// Bytes of a control packet of this version.
    pub fn control_len(self) -> usize {
        CONTROL_HEAD_LEN + 2 * self.team_info_len()
    }

    /// Whether this is the Humanoid Soccer League's layout (v19 and on).
    pub fn is_hsl(self) -> bool {
        self != GcVersion::V18
    }

    fn index(self) -> usize {
        match self {
            GcVersion::V18 => 0,
            GcVersion::V19 => 1,
            GcVersion::V20 => 2,
        }
    }
}

impl std::fmt::Display for GcVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.number())
    }
}

impl Serialize for GcVersion {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(self.number())
    }
}

impl<'de> Deserialize<'de> for GcVersion {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let n = u8::deserialize(d)?;
        Self::from_number(n)
            .ok_or_else(|| serde::de::Error::custom(format!("GameController version {n} is not 18, 19 or 20")))
    }
}

/// The header up to the teams: 18 bytes in every version.
const CONTROL_HEAD_LEN: usize = 18;
/// A team's fields before its robot slots.
const TEAM_HEAD_LEN: usize = 10;
const _: () = assert!(CONTROL_HEAD_LEN + 2 * (TEAM_HEAD_LEN + 2 * MAX_PLAYERS) == 118);
const _: () = assert!(CONTROL_HEAD_LEN + 2 * (TEAM_HEAD_LEN + 4 * MAX_PLAYERS) == 198);
const _: () = assert!(CONTROL_HEAD_LEN + 2 * (TEAM_HEAD_LEN + 3 * MAX_PLAYERS) == 158);

/// Why a packet was refused, or could not be written.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GameControllerError {
    #[error("packet of {len} bytes is too short for a control packet (a header and version byte)")]
    TooShort { len: usize },
    #[error("version-{version} control packet of {len} bytes; version {version} has {expected}")]
    ControlLength { len: usize, version: u8, expected: usize },
    #[error("packet of {len} bytes; a version-{RETURN_VERSION} return packet has {RETURN_LEN}")]
    ReturnLength { len: usize },
    #[error("bad header {got:?}: expected {expected:?}")]
    BadHeader { got: [u8; 4], expected: &'static str },
    #[error("unsupported version {got} (this build reads {expected})")]
    UnsupportedVersion { got: u8, expected: &'static str },
    #[error("version-{version} control packet, but this league takes version {accepted}")]
    NotAccepted { version: u8, accepted: String },
    #[error("invalid {field} value {value}")]
    InvalidValue { field: &'static str, value: u8 },
    #[error("invalid {field}: not a finite number")]
    NotFinite { field: &'static str },
    #[error("{field} {value} does not exist in version {version}")]
    NotInVersion { field: &'static str, value: String, version: u8 },
    #[error("packet of {len} bytes; {what} has {expected}")]
    MonitorLength { len: usize, what: &'static str, expected: usize },
}

/// Defines a wire enum with its code in each version (`_` where a version
/// lacks the value) and the names the GameControllers' headers use.
macro_rules! gc_enum {
    (@code _) => { None };
    (@code $c:literal) => { Some($c) };
    ($(#[$doc:meta])* $name:ident, $field:literal {
        $($variant:ident = ($v18:tt, $v19:tt, $v20:tt)),+ $(,)?
    }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
        pub enum $name {
            $($variant),+
        }

        impl $name {
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The wire code in `version`, if the value exists there.
            pub fn code_in(self, version: GcVersion) -> Option<u8> {
                let codes: [Option<u8>; 3] = match self {
                    $($name::$variant => [gc_enum!(@code $v18), gc_enum!(@code $v19), gc_enum!(@code $v20)]),+
                };
                codes[version.index()]
            }

            /// Whether `version` has this value.
            pub fn exists_in(self, version: GcVersion) -> bool {
                self.code_in(version).is_some()
            }

            /// The values of `version`.
            pub fn of(version: GcVersion) -> impl Iterator<Item = $name> {
                Self::ALL.iter().copied().filter(move |v| v.exists_in(version))
            }

            pub(crate) fn from_code(code: u8, version: GcVersion) -> Result<Self, GameControllerError> {
                Self::ALL
                    .iter()
                    .copied()
                    .find(|v| v.code_in(version) == Some(code))
                    .ok_or(GameControllerError::InvalidValue { field: $field, value: code })
            }

            pub(crate) fn encode(self, version: GcVersion) -> Result<u8, GameControllerError> {
                self.code_in(version).ok_or_else(|| GameControllerError::NotInVersion {
                    field: $field,
                    value: format!("{self:?}"),
                    version: version.number(),
                })
            }
        }
    };
}

gc_enum!(
    /// The game state. The HSL has no STANDBY.
    State, "state" {
        INITIAL = (0, 0, 0), READY = (1, 1, 1), SET = (2, 2, 2), PLAYING = (3, 3, 3), FINISHED = (4, 4, 4),
        STANDBY = (5, _, _),
    }
);
gc_enum!(
    /// The set play under way. The SPL's and the HSL's lists differ: a kick-in
    /// is the HSL's throw-in, a pushing free kick its direct free kick.
    SetPlay, "setPlay" {
        NONE = (0, 0, 0),
        GOAL_KICK = (1, 5, 5),
        PUSHING_FREE_KICK = (2, _, _),
        CORNER_KICK = (3, 6, 6),
        KICK_IN = (4, _, _),
        PENALTY_KICK = (5, 3, 3),
        DIRECT_FREE_KICK = (_, 1, 1),
        INDIRECT_FREE_KICK = (_, 2, 2),
        THROW_IN = (_, 4, 4),
    }
);
gc_enum!(
    /// The phase of the game, as each league names it.
    GamePhase, "gamePhase" {
        NORMAL = (0, 0, 0),
        PENALTYSHOOT = (1, _, _),
        OVERTIME = (2, _, _),
        PENALTY_SHOOT_OUT = (_, 1, 1),
        EXTRA_TIME = (_, 2, 2),
        TIMEOUT = (3, 3, 3),
    }
);
gc_enum!(
    /// Why a robot is off the field, if it is: the SPL's penalties (v18) and
    /// the HSL's, whose codes moved between v19 and v20.
    Penalty, "penalty" {
        NONE = (0, 0, 0),
        ILLEGAL_BALL_CONTACT = (1, _, _),
        PLAYER_PUSHING = (2, _, _),
        ILLEGAL_MOTION_IN_SET = (3, _, _),
        INACTIVE_PLAYER = (4, _, _),
        ILLEGAL_POSITION = (5, _, _),
        LEAVING_THE_FIELD = (6, 7, 8),
        REQUEST_FOR_PICKUP = (7, _, _),
        LOCAL_GAME_STUCK = (8, 3, 4),
        ILLEGAL_POSITION_IN_SET = (9, _, _),
        PLAYER_STANCE = (10, _, _),
        ILLEGAL_MOTION_IN_STANDBY = (11, _, _),
        SUBSTITUTE = (14, 11, 13),
        MANUAL = (15, _, _),
        ILLEGAL_POSITIONING = (_, 1, 1),
        MOTION_IN_SET = (_, 2, 2),
        MOTION_IN_STOP = (_, _, 3),
        INCAPABLE_ROBOT = (_, 4, 5),
        PICK_UP = (_, 5, 6),
        BALL_HOLDING = (_, 6, 7),
        PLAYING_WITH_ARMS_HANDS = (_, 8, 9),
        PUSHING = (_, 9, 10),
        CAUTIONED = (_, _, 11),
        SENT_OFF = (_, 10, 12),
    }
);
gc_enum!(
    /// A team's jersey colour: the same in every version.
    Colour, "colour" {
        BLUE = (0, 0, 0), RED = (1, 1, 1), YELLOW = (2, 2, 2), BLACK = (3, 3, 3), WHITE = (4, 4, 4),
        GREEN = (5, 5, 5), ORANGE = (6, 6, 6), PURPLE = (7, 7, 7), BROWN = (8, 8, 8), GRAY = (9, 9, 9),
    }
);

impl Penalty {
    /// Whether the robot is off for the rest of the game.
    pub fn is_sent_off(self) -> bool {
        self == Penalty::SENT_OFF
    }

    /// Whether the robot does not play: any penalty, or a substitute.
    pub fn keeps_off(self) -> bool {
        self != Penalty::NONE
    }
}

/// The HSL's competition type (divisions) in v19 and v20.
pub const COMPETITION_TYPES_HSL: [&str; 3] = ["SMALL", "MIDDLE", "LARGE"];

/// One robot slot of a team.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct RobotInfo {
    pub penalty: Penalty,
    pub secs_till_unpenalised: u8,
    /// Warnings given (v19 only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warnings: Option<u8>,
    /// Cautions (yellow cards) given (v19 and v20).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cautions: Option<u8>,
}

impl RobotInfo {
    /// A slot with `penalty`, nothing else, in the fields of `version`.
    pub fn new(penalty: Penalty, secs_till_unpenalised: u8, version: GcVersion) -> Self {
        Self {
            penalty,
            secs_till_unpenalised,
            warnings: (version == GcVersion::V19).then_some(0),
            cautions: version.is_hsl().then_some(0),
        }
    }
}

/// One team of a control packet.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct TeamInfo {
    pub team_number: u8,
    pub field_player_colour: Colour,
    pub goalkeeper_colour: Colour,
    /// Player number of the goalkeeper.
    pub goalkeeper: u8,
    pub score: u8,
    pub penalty_shot: u8,
    /// Bits of the penalty shots that scored.
    pub single_shots: u16,
    /// Team messages the team may still send.
    pub message_budget: u16,
    pub players: [RobotInfo; MAX_PLAYERS],
}

/// A control packet (RoboCupGameControlData) of any version.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ControlPacket {
    pub version: GcVersion,
    pub packet_number: u8,
    pub players_per_team: u8,
    /// v18 only: round robin 0, play-off 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub competition_phase: Option<u8>,
    /// v18: normal 0 (or a challenge); v19 and v20: the division, SMALL 0,
    /// MIDDLE 1, LARGE 2.
    pub competition_type: u8,
    /// v19 and v20: play is stopped (a brief stop, or a set play being placed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<bool>,
    pub game_phase: GamePhase,
    pub state: State,
    pub set_play: SetPlay,
    pub first_half: bool,
    /// The team number of the team that kicks; `None` for neither (wire
    /// value 255). JSON gives the wire value and its meaning.
    #[serde(serialize_with = "kicking_team_json")]
    pub kicking_team: Option<u8>,
    /// Seconds left in the half (negative in added time).
    pub secs_remaining: i16,
    /// The state's own clock (e.g. the ready or set-play countdown), s.
    pub secondary_time: i16,
    pub teams: [TeamInfo; 2],
}

impl ControlPacket {
    /// The team numbered `team`, if the packet lists it.
    pub fn team(&self, team: u8) -> Option<&TeamInfo> {
        self.teams.iter().find(|t| t.team_number == team)
    }

    /// Whether play is stopped (never in v18, which has no such flag).
    pub fn is_stopped(&self) -> bool {
        self.stopped == Some(true)
    }
}

/// `{"wire": 255, "meaning": "none"}`: the byte as sent, and what it says.
fn kicking_team_json<S: Serializer>(team: &Option<u8>, s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Kicking {
        wire: u8,
        meaning: String,
    }
    let k = match team {
        Some(t) => Kicking { wire: *t, meaning: format!("team {t}") },
        None => Kicking { wire: NO_KICKING_TEAM, meaning: "none (neither team)".into() },
    };
    k.serialize(s)
}

/// A robot's return packet (RoboCupGameControlReturnData).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReturnPacket {
    pub player_number: u8,
    pub team_number: u8,
    pub fallen: bool,
    /// x mm, y mm, heading rad, in the team's field frame.
    pub pose: [f32; 3],
    /// Seconds since the robot last saw the ball; −1 when never.
    pub ball_age: f32,
    /// Ball relative to the robot, mm.
    pub ball: [f32; 2],
}
