//! `touchline referee`: the referee protocols as tools. A captured packet
//! is recognised by its length and header and decoded strictly.

use serde::Serialize;
use touchline_net::referee::gamecontroller::{
    ControlPacket, GameControllerError, Penalty, RETURN_LEN, ReturnPacket, SetPlay, decode_control, decode_return,
};

/// A decoded GameController packet of either direction.
#[derive(Debug, Serialize)]
#[serde(tag = "packet", rename_all = "snake_case")]
pub enum RefereePacket {
    Control(ControlPacket),
    Return(ReturnPacket),
}

/// Decodes a control packet, or a return packet when it has a return
/// packet's length; anything else is refused as a control packet.
pub fn decode_packet(bytes: &[u8]) -> Result<RefereePacket, GameControllerError> {
    match bytes.len() {
        RETURN_LEN => decode_return(bytes).map(RefereePacket::Return),
        // Anything else must be a control packet; its decoder names the fault.
        _ => decode_control(bytes).map(RefereePacket::Control),
    }
}

impl RefereePacket {
    /// One line for people: "PLAYING (first half, 580 s) · team 5 1 : 0 team 12 · penalised: 12#3 PLAYER_PUSHING 45 s".
    pub fn summary(&self) -> String {
        match self {
            RefereePacket::Control(p) => {
                let [home, away] = &p.teams;
                let half = if p.first_half { "first half" } else { "second half" };
                let set_play =
                    if p.set_play == SetPlay::NONE { String::new() } else { format!(" · {:?}", p.set_play) };
                let kicking = p.kicking_team.map_or_else(String::new, |k| format!(" · kick: team {k}"));
                let penalised: Vec<String> = p
                    .teams
                    .iter()
                    .flat_map(|t| {
                        let playing = t.players.iter().take(usize::from(p.players_per_team)).enumerate();
                        playing.filter(|(_, r)| r.penalty != Penalty::NONE).map(move |(i, r)| {
                            format!("{}#{} {:?} {} s", t.team_number, i + 1, r.penalty, r.secs_till_unpenalised)
                        })
                    })
                    .collect();
                let penalised = if penalised.is_empty() {
                    String::new()
                } else {
                    format!(" · penalised: {}", penalised.join(", "))
                };
                format!(
                    "{:?} ({half}, {} s){set_play}{kicking} · team {} {} : {} team {}{penalised}",
                    p.state, p.secs_remaining, home.team_number, home.score, away.score, away.team_number
                )
            }
            RefereePacket::Return(r) => format!(
                "return from team {} player {}{} · pose ({:.0}, {:.0}) mm {:.2} rad · ball age {:.1} s",
                r.team_number,
                r.player_number,
                if r.fallen { " (fallen)" } else { "" },
                r.pose[0],
                r.pose[1],
                r.pose[2],
                r.ball_age
            ),
        }
    }
}
