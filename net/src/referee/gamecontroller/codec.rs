//! The byte layouts of the control and return packets: little-endian and
//! packed, as the GameControllers' C headers. The control packet's version
//! byte picks the layout; everything before the teams is the same size in
//! every version, though v19 and v20 put `stopped` where v18 had
//! `competitionPhase`'s neighbour.

use super::{
    CONTROL_HEADER, CONTROL_PREFIX_LEN, Colour, ControlPacket, GameControllerError, GamePhase, GcVersion, MAX_PLAYERS,
    NO_KICKING_TEAM, Penalty, RETURN_HEADER, RETURN_LEN, RETURN_VERSION, ReturnPacket, RobotInfo, SetPlay, State,
    TeamInfo,
};

/// Reads little-endian fields from a buffer whose length is already checked.
pub(super) struct Fields<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) at: usize,
}

impl Fields<'_> {
    pub(super) fn u8(&mut self) -> u8 {
        let v = self.bytes.get(self.at).copied().unwrap_or_default();
        self.at += 1;
        v
    }
    fn two(&mut self) -> [u8; 2] {
        [self.u8(), self.u8()]
    }
    pub(super) fn four(&mut self) -> [u8; 4] {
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

/// The versions this build reads, for error messages.
const READS: &str = "18, 19 and 20";

/// The version a control packet says it is, checking only its header: what
/// a listener looks at before it decides whether its league takes it.
pub fn control_version(bytes: &[u8]) -> Result<GcVersion, GameControllerError> {
    if bytes.len() < CONTROL_PREFIX_LEN {
        return Err(GameControllerError::TooShort { len: bytes.len() });
    }
    let mut f = Fields { bytes, at: 0 };
    let got = f.four();
    if got != CONTROL_HEADER {
        return Err(GameControllerError::BadHeader { got, expected: "RGme" });
    }
    let v = f.u8();
    GcVersion::from_number(v).ok_or(GameControllerError::UnsupportedVersion { got: v, expected: READS })
}

/// Decodes a control packet of any version, checking everything.
pub fn decode_control(bytes: &[u8]) -> Result<ControlPacket, GameControllerError> {
    let version = control_version(bytes)?;
    if bytes.len() != version.control_len() {
        return Err(GameControllerError::ControlLength {
            len: bytes.len(),
            version: version.number(),
            expected: version.control_len(),
        });
    }
    let mut f = Fields { bytes, at: CONTROL_PREFIX_LEN };
    let packet_number = f.u8();
    let players_per_team = f.u8();
    if usize::from(players_per_team) > MAX_PLAYERS {
        return Err(GameControllerError::InvalidValue { field: "playersPerTeam", value: players_per_team });
    }
    let (competition_phase, competition_type, stopped) = if version.is_hsl() {
        let competition_type = f.u8();
        if usize::from(competition_type) >= super::COMPETITION_TYPES_HSL.len() {
            return Err(GameControllerError::InvalidValue { field: "competitionType", value: competition_type });
        }
        (None, competition_type, Some(f.bool("stopped")?))
    } else {
        let phase = f.u8();
        (Some(phase), f.u8(), None)
    };
    let game_phase = GamePhase::from_code(f.u8(), version)?;
    let state = State::from_code(f.u8(), version)?;
    let set_play = SetPlay::from_code(f.u8(), version)?;
    let first_half = f.bool("firstHalf")?;
    let kicking_team = match f.u8() {
        NO_KICKING_TEAM => None,
        team => Some(team),
    };
    let secs_remaining = i16::from_le_bytes(f.two());
    let secondary_time = i16::from_le_bytes(f.two());
    let teams = [read_team(&mut f, version)?, read_team(&mut f, version)?];
    if let Some(k) = kicking_team
        && !teams.iter().any(|t| t.team_number == k)
    {
        return Err(GameControllerError::InvalidValue { field: "kickingTeam", value: k });
    }
    Ok(ControlPacket {
        version,
        packet_number,
        players_per_team,
        competition_phase,
        competition_type,
        stopped,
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

/// Decodes a control packet whose version is one of `accepted` (a league's).
pub fn decode_control_accepting(bytes: &[u8], accepted: &[GcVersion]) -> Result<ControlPacket, GameControllerError> {
    let version = control_version(bytes)?;
    if !accepted.contains(&version) {
        let names: Vec<String> = accepted.iter().map(|v| v.to_string()).collect();
        return Err(GameControllerError::NotAccepted { version: version.number(), accepted: names.join(" or ") });
    }
    decode_control(bytes)
}

fn read_team(f: &mut Fields<'_>, version: GcVersion) -> Result<TeamInfo, GameControllerError> {
    let team_number = f.u8();
    let field_player_colour = Colour::from_code(f.u8(), version)?;
    let goalkeeper_colour = Colour::from_code(f.u8(), version)?;
    let goalkeeper = f.u8();
    let score = f.u8();
    let penalty_shot = f.u8();
    let single_shots = u16::from_le_bytes(f.two());
    let message_budget = u16::from_le_bytes(f.two());
    let mut players = [RobotInfo::new(Penalty::NONE, 0, version); MAX_PLAYERS];
    for p in &mut players {
        let penalty = Penalty::from_code(f.u8(), version)?;
        let secs_till_unpenalised = f.u8();
        let warnings = (version == GcVersion::V19).then(|| f.u8());
        let cautions = version.is_hsl().then(|| f.u8());
        *p = RobotInfo { penalty, secs_till_unpenalised, warnings, cautions };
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

/// A field that `version` has must be given, one it lacks must not be.
fn fits<T: Copy + std::fmt::Debug>(
    field: &'static str,
    value: Option<T>,
    version: GcVersion,
    has: bool,
) -> Result<Option<T>, GameControllerError> {
    match (value, has) {
        (Some(v), true) => Ok(Some(v)),
        (None, false) => Ok(None),
        (v, _) => Err(GameControllerError::NotInVersion {
            field,
            value: v.map_or_else(|| "missing".to_string(), |v| format!("{v:?}")),
            version: version.number(),
        }),
    }
}

/// Encodes a control packet in its version: what the referee simulator
/// sends. A value or field its version lacks (STANDBY in v20, `stopped` in
/// v18) is an error, not a silent substitute.
pub fn encode_control(p: &ControlPacket) -> Result<Vec<u8>, GameControllerError> {
    let v = p.version;
    let mut out = Vec::with_capacity(v.control_len());
    out.extend_from_slice(&CONTROL_HEADER);
    out.extend_from_slice(&[v.number(), p.packet_number, p.players_per_team]);
    let phase = fits("competitionPhase", p.competition_phase, v, !v.is_hsl())?;
    let stopped = fits("stopped", p.stopped, v, v.is_hsl())?;
    match (phase, stopped) {
        (Some(phase), None) => out.extend_from_slice(&[phase, p.competition_type]),
        (None, Some(stopped)) => out.extend_from_slice(&[p.competition_type, u8::from(stopped)]),
        _ => unreachable!("fits() gives exactly one of them for each version"),
    }
    out.extend_from_slice(&[
        p.game_phase.encode(v)?,
        p.state.encode(v)?,
        p.set_play.encode(v)?,
        u8::from(p.first_half),
        p.kicking_team.unwrap_or(NO_KICKING_TEAM),
    ]);
    out.extend_from_slice(&p.secs_remaining.to_le_bytes());
    out.extend_from_slice(&p.secondary_time.to_le_bytes());
    for t in &p.teams {
        out.extend_from_slice(&[
            t.team_number,
            t.field_player_colour.encode(v)?,
            t.goalkeeper_colour.encode(v)?,
            t.goalkeeper,
            t.score,
            t.penalty_shot,
        ]);
        out.extend_from_slice(&t.single_shots.to_le_bytes());
        out.extend_from_slice(&t.message_budget.to_le_bytes());
        for r in &t.players {
            out.extend_from_slice(&[r.penalty.encode(v)?, r.secs_till_unpenalised]);
            if let Some(w) = fits("warnings", r.warnings, v, v == GcVersion::V19)? {
                out.push(w);
            }
            if let Some(c) = fits("cautions", r.cautions, v, v.is_hsl())? {
                out.push(c);
            }
        }
    }
    debug_assert_eq!(out.len(), v.control_len());
    Ok(out)
}

/// Decodes a return packet, checking everything.
pub fn decode_return(bytes: &[u8]) -> Result<ReturnPacket, GameControllerError> {
    if bytes.len() != RETURN_LEN {
        return Err(GameControllerError::ReturnLength { len: bytes.len() });
    }
    let mut f = Fields { bytes, at: 0 };
    let got = f.four();
    if got != RETURN_HEADER {
        return Err(GameControllerError::BadHeader { got, expected: "RGrt" });
    }
    let version = f.u8();
    if version != RETURN_VERSION {
        return Err(GameControllerError::UnsupportedVersion { got: version, expected: "return version 4" });
    }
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
