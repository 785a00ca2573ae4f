//! `touchline referee`: the referee protocols as tools. A captured packet
//! is recognised by its length and header and decoded strictly.

use serde::Serialize;
use touchline_net::referee::gamecontroller::monitor::{
    FORWARDED_STATUS_LEN, ForwardedStatus, MONITOR_REQUEST_HEADER, MonitorRequest, decode_forwarded_status,
    decode_monitor_request,
};
use touchline_net::referee::gamecontroller::{
    ControlPacket, GameControllerError, Penalty, RETURN_HEADER, RETURN_LEN, ReturnPacket, SetPlay, decode_control,
    decode_return,
};

/// A decoded GameController packet of any direction.
#[derive(Debug, Serialize)]
#[serde(tag = "packet", rename_all = "snake_case")]
pub enum RefereePacket {
    Control(Box<ControlPacket>),
    Return(ReturnPacket),
    MonitorRequest(MonitorRequest),
    ForwardedStatus(ForwardedStatus),
}

/// Decodes a return packet, a monitor request or a forwarded status packet
/// when the bytes have one's length and header; anything else is refused as
/// a control packet, whose decoder names the fault (and the version found).
pub fn decode_packet(bytes: &[u8]) -> Result<RefereePacket, GameControllerError> {
    let forwarded = bytes.len() == FORWARDED_STATUS_LEN && bytes.get(4..8) == Some(&RETURN_HEADER[..]);
    match bytes.len() {
        RETURN_LEN => decode_return(bytes).map(RefereePacket::Return),
        _ if bytes.starts_with(&MONITOR_REQUEST_HEADER) => {
            decode_monitor_request(bytes).map(RefereePacket::MonitorRequest)
        }
        _ if forwarded => decode_forwarded_status(bytes).map(RefereePacket::ForwardedStatus),
        _ => decode_control(bytes).map(|p| RefereePacket::Control(Box::new(p))),
    }
}

fn return_summary(r: &ReturnPacket) -> String {
    format!(
        "return from team {} player {}{} · pose ({:.0}, {:.0}) mm {:.2} rad · ball age {:.1} s",
        r.team_number,
        r.player_number,
        if r.fallen { " (fallen)" } else { "" },
        r.pose[0],
        r.pose[1],
        r.pose[2],
        r.ball_age
    )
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
                let stopped = if p.is_stopped() { " · STOPPED" } else { "" };
                let cautions: Vec<String> = p
                    .teams
                    .iter()
                    .flat_map(|t| {
                        t.players.iter().enumerate().filter_map(move |(i, r)| {
                            r.cautions.filter(|&c| c > 0).map(|c| format!("{}#{} {c}", t.team_number, i + 1))
                        })
                    })
                    .collect();
                let cautions =
                    if cautions.is_empty() { String::new() } else { format!(" · cautions: {}", cautions.join(", ")) };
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
                    "v{} {:?} ({half}, {} s){stopped}{set_play}{kicking} · team {} {} : {} team {}{penalised}{cautions}",
                    p.version, p.state, p.secs_remaining, home.team_number, home.score, away.score, away.team_number
                )
            }
            RefereePacket::Return(r) => return_summary(r),
            RefereePacket::MonitorRequest(r) => format!("monitor request (RGTr, version {})", r.version),
            RefereePacket::ForwardedStatus(f) => {
                format!("forwarded from {}: {}", f.robot_address, return_summary(&f.status))
            }
        }
    }
}
