//! The SPL GameController's packets, version 18 (DESIGN.md "SPL
//! GameController"): the control packet the referee broadcasts on UDP 3838
//! and the return packet each robot sends to 3939. Decoding is strict: the
//! length, the header, the version and every enumerated value are checked,
//! and a bad packet is an error value, never a panic.

use serde::{Deserialize, Serialize};

/// UDP port of the control packets.
pub const CONTROL_PORT: u16 = 3838;
/// UDP port of the robots' return packets.
pub const RETURN_PORT: u16 = 3939;
pub const CONTROL_HEADER: [u8; 4] = *b"RGme";
pub const CONTROL_VERSION: u8 = 18;
pub const CONTROL_LEN: usize = 118;
pub const RETURN_HEADER: [u8; 4] = *b"RGrt";
pub const RETURN_VERSION: u8 = 4;
pub const RETURN_LEN: usize = 32;
/// Robot slots per team in a control packet.
pub const MAX_PLAYERS: usize = 20;
/// `kicking_team` when no team kicks.
const NO_KICKING_TEAM: u8 = 255;
const TEAM_INFO_LEN: usize = 50;
const HEADER_LEN: usize = 18;
const _: () = assert!(HEADER_LEN + 2 * TEAM_INFO_LEN == CONTROL_LEN);

/// Why a packet was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GameControllerError {
    #[error("packet of {len} bytes; a version-{CONTROL_VERSION} control packet has {CONTROL_LEN}")]
    ControlLength { len: usize },
    #[error("packet of {len} bytes; a version-{RETURN_VERSION} return packet has {RETURN_LEN}")]
    ReturnLength { len: usize },
    #[error("bad header {got:?}: expected {expected:?}")]
    BadHeader { got: [u8; 4], expected: &'static str },
    #[error("unsupported version {got} (this build reads {expected})")]
    UnsupportedVersion { got: u8, expected: u8 },
    #[error("invalid {field} value {value}")]
    InvalidValue { field: &'static str, value: u8 },
    #[error("invalid {field}: not a finite number")]
    NotFinite { field: &'static str },
}

/// Defines a wire enum with its codes and the names the GameController uses.
macro_rules! gc_enum {
    ($(#[$doc:meta])* $name:ident, $field:literal { $($variant:ident = $code:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
        #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
        pub enum $name {
            $($variant),+
        }

        impl $name {
            pub fn code(self) -> u8 {
                match self {
                    $($name::$variant => $code),+
                }
            }
            fn from_code(code: u8) -> Result<Self, GameControllerError> {
                match code {
                    $($code => Ok($name::$variant),)+
                    value => Err(GameControllerError::InvalidValue { field: $field, value }),
                }
            }
        }
    };
}

gc_enum!(
    /// The game state.
    State, "state" { INITIAL = 0, READY = 1, SET = 2, PLAYING = 3, FINISHED = 4, STANDBY = 5 }
);
gc_enum!(
    /// The set play under way.
    SetPlay, "setPlay" {
        NONE = 0, GOAL_KICK = 1, PUSHING_FREE_KICK = 2, CORNER_KICK = 3, KICK_IN = 4, PENALTY_KICK = 5,
    }
);
gc_enum!(
    /// The phase of the game.
    GamePhase, "gamePhase" { NORMAL = 0, PENALTYSHOOT = 1, OVERTIME = 2, TIMEOUT = 3 }
);
gc_enum!(
    /// Why a robot is off the field, if it is.
    Penalty, "penalty" {
        NONE = 0,
        ILLEGAL_BALL_CONTACT = 1,
        PLAYER_PUSHING = 2,
        ILLEGAL_MOTION_IN_SET = 3,
        INACTIVE_PLAYER = 4,
        ILLEGAL_POSITION = 5,
        LEAVING_THE_FIELD = 6,
        REQUEST_FOR_PICKUP = 7,
        LOCAL_GAME_STUCK = 8,
        ILLEGAL_POSITION_IN_SET = 9,
        PLAYER_STANCE = 10,
        ILLEGAL_MOTION_IN_STANDBY = 11,
        SUBSTITUTE = 14,
        MANUAL = 15,
    }
);
gc_enum!(
    /// A team's jersey colour.
    Colour, "colour" {
        BLUE = 0, RED = 1, YELLOW = 2, BLACK = 3, WHITE = 4, GREEN = 5, ORANGE = 6, PURPLE = 7, BROWN = 8, GRAY = 9,
    }
);

/// One robot slot of a team.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct RobotInfo {
    pub penalty: Penalty,
    pub secs_till_unpenalised: u8,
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

/// A control packet (RoboCupGameControlData).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ControlPacket {
    pub packet_number: u8,
    pub players_per_team: u8,
    pub competition_phase: u8,
    pub competition_type: u8,
    pub game_phase: GamePhase,
    pub state: State,
    pub set_play: SetPlay,
    pub first_half: bool,
    /// The team number of the team that kicks; `None` for neither.
    pub kicking_team: Option<u8>,
    /// Seconds left in the half (negative in added time).
    pub secs_remaining: i16,
    /// The state's own clock (e.g. the ready or set-play countdown), s.
    pub secondary_time: i16,
    pub teams: [TeamInfo; 2],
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

/// Reads little-endian fields from a buffer whose length is already checked.
struct Fields<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Fields<'_> {
    fn u8(&mut self) -> u8 {
        let v = self.bytes.get(self.at).copied().unwrap_or_default();
        self.at += 1;
        v
    }
    fn two(&mut self) -> [u8; 2] {
        [self.u8(), self.u8()]
    }
    fn four(&mut self) -> [u8; 4] {
        [self.u8(), self.u8(), self.u8(), self.u8()]
    }
    /// A flag byte: 0 or 1, anything else refused.
    fn bool(&mut self, field: &'static str) -> Result<bool, GameControllerError> {
        match self.u8() {
            0 => Ok(false),
            1 => Ok(true),
            value => Err(GameControllerError::InvalidValue { field, value }),
        }
    }
    fn f32(&mut self, field: &'static str) -> Result<f32, GameControllerError> {
        let v = f32::from_le_bytes(self.four());
        if v.is_finite() { Ok(v) } else { Err(GameControllerError::NotFinite { field }) }
    }
}

fn check_head(f: &mut Fields<'_>, header: [u8; 4], name: &'static str, version: u8) -> Result<(), GameControllerError> {
    let got = f.four();
    if got != header {
        return Err(GameControllerError::BadHeader { got, expected: name });
    }
    let v = f.u8();
    if v != version {
        return Err(GameControllerError::UnsupportedVersion { got: v, expected: version });
    }
    Ok(())
}

/// Decodes a control packet, checking everything.
pub fn decode_control(bytes: &[u8]) -> Result<ControlPacket, GameControllerError> {
    if bytes.len() != CONTROL_LEN {
        return Err(GameControllerError::ControlLength { len: bytes.len() });
    }
    let mut f = Fields { bytes, at: 0 };
    check_head(&mut f, CONTROL_HEADER, "RGme", CONTROL_VERSION)?;
    let packet_number = f.u8();
    let players_per_team = f.u8();
    if usize::from(players_per_team) > MAX_PLAYERS {
        return Err(GameControllerError::InvalidValue { field: "playersPerTeam", value: players_per_team });
    }
    let competition_phase = f.u8();
    let competition_type = f.u8();
    let game_phase = GamePhase::from_code(f.u8())?;
    let state = State::from_code(f.u8())?;
    let set_play = SetPlay::from_code(f.u8())?;
    let first_half = f.bool("firstHalf")?;
    let kicking_team = match f.u8() {
        NO_KICKING_TEAM => None,
        team => Some(team),
    };
    let secs_remaining = i16::from_le_bytes(f.two());
    let secondary_time = i16::from_le_bytes(f.two());
    let teams = [read_team(&mut f)?, read_team(&mut f)?];
    if let Some(k) = kicking_team
        && !teams.iter().any(|t| t.team_number == k)
    {
        return Err(GameControllerError::InvalidValue { field: "kickingTeam", value: k });
    }
    Ok(ControlPacket {
        packet_number,
        players_per_team,
        competition_phase,
        competition_type,
        game_phase,
        state,
        set_play,
        first_half,
        kicking_team,
        secs_remaining,
        secondary_time,
        teams,
    })
}

fn read_team(f: &mut Fields<'_>) -> Result<TeamInfo, GameControllerError> {
    let team_number = f.u8();
    let field_player_colour = Colour::from_code(f.u8())?;
    let goalkeeper_colour = Colour::from_code(f.u8())?;
    let goalkeeper = f.u8();
    let score = f.u8();
    let penalty_shot = f.u8();
    let single_shots = u16::from_le_bytes(f.two());
    let message_budget = u16::from_le_bytes(f.two());
    let mut players = [RobotInfo { penalty: Penalty::NONE, secs_till_unpenalised: 0 }; MAX_PLAYERS];
    for p in &mut players {
        *p = RobotInfo { penalty: Penalty::from_code(f.u8())?, secs_till_unpenalised: f.u8() };
    }
    Ok(TeamInfo {
        team_number,
        field_player_colour,
        goalkeeper_colour,
        goalkeeper,
        score,
        penalty_shot,
        single_shots,
        message_budget,
        players,
    })
}

/// Encodes a control packet: what the station sends when it is the referee.
pub fn encode_control(p: &ControlPacket) -> [u8; CONTROL_LEN] {
    let mut out = Vec::with_capacity(CONTROL_LEN);
    out.extend_from_slice(&CONTROL_HEADER);
    out.extend_from_slice(&[
        CONTROL_VERSION,
        p.packet_number,
        p.players_per_team,
        p.competition_phase,
        p.competition_type,
        p.game_phase.code(),
        p.state.code(),
        p.set_play.code(),
        u8::from(p.first_half),
        p.kicking_team.unwrap_or(NO_KICKING_TEAM),
    ]);
    out.extend_from_slice(&p.secs_remaining.to_le_bytes());
    out.extend_from_slice(&p.secondary_time.to_le_bytes());
    for t in &p.teams {
        out.extend_from_slice(&[
            t.team_number,
            t.field_player_colour.code(),
            t.goalkeeper_colour.code(),
            t.goalkeeper,
            t.score,
            t.penalty_shot,
        ]);
        out.extend_from_slice(&t.single_shots.to_le_bytes());
        out.extend_from_slice(&t.message_budget.to_le_bytes());
        for r in &t.players {
            out.extend_from_slice(&[r.penalty.code(), r.secs_till_unpenalised]);
        }
    }
    let mut packet = [0u8; CONTROL_LEN];
    packet.copy_from_slice(&out);
    packet
}

/// Decodes a return packet, checking everything.
pub fn decode_return(bytes: &[u8]) -> Result<ReturnPacket, GameControllerError> {
    if bytes.len() != RETURN_LEN {
        return Err(GameControllerError::ReturnLength { len: bytes.len() });
    }
    let mut f = Fields { bytes, at: 0 };
    check_head(&mut f, RETURN_HEADER, "RGrt", RETURN_VERSION)?;
    let player_number = f.u8();
    let team_number = f.u8();
    let fallen = f.bool("fallen")?;
    let pose = [f.f32("pose")?, f.f32("pose")?, f.f32("pose")?];
    let ball_age = f.f32("ballAge")?;
    let ball = [f.f32("ball")?, f.f32("ball")?];
    Ok(ReturnPacket { player_number, team_number, fallen, pose, ball_age, ball })
}

/// Encodes a robot's return packet.
pub fn encode_return(p: &ReturnPacket) -> [u8; RETURN_LEN] {
    let mut out = Vec::with_capacity(RETURN_LEN);
    out.extend_from_slice(&RETURN_HEADER);
    out.extend_from_slice(&[RETURN_VERSION, p.player_number, p.team_number, u8::from(p.fallen)]);
    for v in p.pose.iter().chain([p.ball_age].iter()).chain(p.ball.iter()) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let mut packet = [0u8; RETURN_LEN];
    packet.copy_from_slice(&out);
    packet
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Team 5 (blue) against team 12 (red), 7 players, playing; robot 3 of
    /// team 12 is out for pushing with 45 s to go; the unused slots are
    /// substitutes.
    fn playing() -> ControlPacket {
        let team = |number, colour, keeper_colour, score| {
            let mut players = [RobotInfo { penalty: Penalty::SUBSTITUTE, secs_till_unpenalised: 0 }; MAX_PLAYERS];
            for p in players.iter_mut().take(7) {
                *p = RobotInfo { penalty: Penalty::NONE, secs_till_unpenalised: 0 };
            }
            TeamInfo {
                team_number: number,
                field_player_colour: colour,
                goalkeeper_colour: keeper_colour,
                goalkeeper: 1,
                score,
                penalty_shot: 0,
                single_shots: 0,
                message_budget: 1200,
                players,
            }
        };
        let mut away = team(12, Colour::RED, Colour::BLACK, 0);
        away.players[2] = RobotInfo { penalty: Penalty::PLAYER_PUSHING, secs_till_unpenalised: 45 };
        ControlPacket {
            packet_number: 4,
            players_per_team: 7,
            competition_phase: 0,
            competition_type: 0,
            game_phase: GamePhase::NORMAL,
            state: State::PLAYING,
            set_play: SetPlay::NONE,
            first_half: true,
            kicking_team: None,
            secs_remaining: 580,
            secondary_time: 0,
            teams: [team(5, Colour::BLUE, Colour::YELLOW, 1), away],
        }
    }

    #[test]
    fn control_packet_layout_is_the_v18_one() {
        let bytes = encode_control(&playing());
        assert_eq!(&bytes[..5], b"RGme\x12");
        // State PLAYING at offset 10, kickingTeam 255 at 13, secsRemaining at 14.
        assert_eq!((bytes[10], bytes[13]), (3, 255));
        assert_eq!(i16::from_le_bytes([bytes[14], bytes[15]]), 580);
        // The second team starts after the 18-byte header and one 50-byte team.
        assert_eq!(bytes[68], 12);
        // Its robot 3: penalty 2, 45 s, at 68 + 10 + 2 * 2.
        assert_eq!((bytes[82], bytes[83]), (2, 45));
        assert_eq!(decode_control(&bytes).unwrap(), playing());
    }

    #[test]
    fn names_serialise_as_the_gamecontroller_spells_them() {
        let json = serde_json::to_value(playing()).unwrap();
        assert_eq!(json["state"], "PLAYING");
        assert_eq!(json["set_play"], "NONE");
        assert_eq!(json["teams"][1]["players"][2]["penalty"], "PLAYER_PUSHING");
        assert_eq!(json["teams"][0]["field_player_colour"], "BLUE");
        assert_eq!(json["kicking_team"], serde_json::Value::Null);
    }

    #[test]
    fn bad_packets_get_a_clear_error() {
        let good = encode_control(&playing());
        assert_eq!(decode_control(&good[..117]), Err(GameControllerError::ControlLength { len: 117 }));
        let mut b = good;
        b[0] = b'X';
        assert!(matches!(decode_control(&b), Err(GameControllerError::BadHeader { .. })));
        let mut b = good;
        b[4] = 17;
        assert_eq!(decode_control(&b), Err(GameControllerError::UnsupportedVersion { got: 17, expected: 18 }));
        let mut b = good;
        b[10] = 6;
        assert_eq!(decode_control(&b), Err(GameControllerError::InvalidValue { field: "state", value: 6 }));
        let mut b = good;
        b[82] = 12;
        assert_eq!(decode_control(&b), Err(GameControllerError::InvalidValue { field: "penalty", value: 12 }));
        let mut b = good;
        b[13] = 7;
        assert_eq!(decode_control(&b), Err(GameControllerError::InvalidValue { field: "kickingTeam", value: 7 }));
        let e = decode_control(&good[..10]).unwrap_err().to_string();
        assert!(e.contains("10 bytes") && e.contains("118"), "{e}");
    }

    #[test]
    fn return_packet_round_trips_and_refuses_garbage() {
        let p = ReturnPacket {
            player_number: 3,
            team_number: 5,
            fallen: true,
            pose: [1200.0, -300.0, 0.5],
            ball_age: 1.25,
            ball: [800.0, 40.0],
        };
        let bytes = encode_return(&p);
        assert_eq!(&bytes[..5], b"RGrt\x04");
        assert_eq!(decode_return(&bytes).unwrap(), p);
        let mut b = bytes;
        b[7] = 2;
        assert_eq!(decode_return(&b), Err(GameControllerError::InvalidValue { field: "fallen", value: 2 }));
        let mut b = bytes;
        b[8..12].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(decode_return(&b), Err(GameControllerError::NotFinite { field: "pose" }));
        assert_eq!(decode_return(&bytes[..31]), Err(GameControllerError::ReturnLength { len: 31 }));
    }

    proptest! {
        #[test]
        fn any_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let _ = decode_control(&bytes);
            let _ = decode_return(&bytes);
        }

        #[test]
        fn any_corruption_of_a_good_packet_never_panics(at in 0..CONTROL_LEN, value in any::<u8>()) {
            let mut b = encode_control(&playing());
            b[at] = value;
            if let Ok(p) = decode_control(&b) {
                prop_assert_eq!(encode_control(&p), b);
            }
        }
    }
}
