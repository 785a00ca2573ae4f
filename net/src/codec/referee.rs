//! The referee's call relayed by the basestation to one robot (kind 6;
//! thesis §3.2.1.5), and the referee block a sensor frame carries too.

use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{RobotId, TeamColour};

use super::frame::{DecodeError, Kind};
use super::wire::{Reader, U8, Writer, bit, phase_code, phase_from_code, set_piece_code, set_piece_from_code};
use super::wire::{team_code, team_from_code};

/// phase, set piece, kicker, two scores.
pub(super) const REFEREE_LEN: usize = 5 * U8;
/// robot, flags, referee.
pub(super) const REFEREE_RELAY_PAYLOAD: usize = 2 * U8 + REFEREE_LEN;

const RELAY_FLAG_PENALIZED: u8 = 1 << 0;
const RELAY_FLAGS_KNOWN: u8 = RELAY_FLAG_PENALIZED;
/// Kicker code for "no team" (a dropped ball).
const KICKER_NONE: u8 = 0;

/// The referee's call as the basestation relays it to one robot (§3.2.1.5):
/// the team-wide call with that robot's own `penalized`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RefereeRelay {
    /// The robot it is meant for; a robot ignores a relay for another.
    pub robot: RobotId,
    pub signal: RefereeSignal,
}

/// Encodes a relayed referee call.
pub fn encode_referee(relay: &RefereeRelay, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Referee, sent_unix_us);
    w.u8(relay.robot);
    w.u8(bit(relay.signal.penalized, RELAY_FLAG_PENALIZED));
    write_referee(&mut w, &relay.signal);
    w.finish()
}

pub(super) fn read_referee(r: &mut Reader<'_>) -> Result<RefereeRelay, DecodeError> {
    let robot = r.u8("relay.robot")?;
    let flags = r.flags("relay.flags", RELAY_FLAGS_KNOWN)?;
    let signal = read_referee_signal(r, flags & RELAY_FLAG_PENALIZED != 0)?;
    Ok(RefereeRelay { robot, signal })
}

/// The team-wide part of a referee signal; `penalized` travels in the flags.
pub(super) fn write_referee(w: &mut Writer, r: &RefereeSignal) {
    w.u8(phase_code(r.phase));
    w.u8(set_piece_code(r.set_piece));
    w.u8(r.kicker.map_or(KICKER_NONE, kicker_code));
    w.u8(r.score_cyan);
    w.u8(r.score_magenta);
}

pub(super) fn read_referee_signal(r: &mut Reader<'_>, penalized: bool) -> Result<RefereeSignal, DecodeError> {
    let phase = phase_from_code(r.u8("referee.phase")?).ok_or(DecodeError::InvalidField("referee.phase"))?;
    let set_piece =
        set_piece_from_code(r.u8("referee.set_piece")?).ok_or(DecodeError::InvalidField("referee.set_piece"))?;
    let kicker = match r.u8("referee.kicker")? {
        KICKER_NONE => None,
        code => Some(kicker_from_code(code).ok_or(DecodeError::InvalidField("referee.kicker"))?),
    };
    Ok(RefereeSignal {
        phase,
        set_piece,
        kicker,
        score_cyan: r.u8("referee.score")?,
        score_magenta: r.u8("referee.score")?,
        penalized,
    })
}

/// Kicker codes are the team codes shifted by one, leaving 0 for "none".
fn kicker_code(t: TeamColour) -> u8 {
    team_code(t) + 1
}
fn kicker_from_code(c: u8) -> Option<TeamColour> {
    c.checked_sub(1).and_then(team_from_code)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{STAMP, arb_relay, fix_length};
    use crate::codec::{Body, Datagram, HEADER_LEN, decode};
    use proptest::prelude::*;
    use touchline_agent::messages::{RefereePhase, SetPiece};

    #[test]
    fn relays_with_bad_codes_are_refused_by_field() {
        let relay = RefereeRelay {
            robot: 2,
            signal: RefereeSignal {
                phase: RefereePhase::Prepare,
                set_piece: SetPiece::CornerKick,
                kicker: Some(TeamColour::Magenta),
                score_cyan: 1,
                score_magenta: 3,
                penalized: true,
            },
        };
        let good = encode_referee(&relay, 7);
        assert_eq!(good.len(), HEADER_LEN + REFEREE_RELAY_PAYLOAD);
        assert_eq!(decode(&good).unwrap().body, Body::Referee(relay));
        // Payload: robot, flags, phase, set piece, kicker, scores.
        for (offset, value, field) in
            [(1, 0x02, "relay.flags"), (2, 3, "referee.phase"), (3, 7, "referee.set_piece"), (4, 3, "referee.kicker")]
        {
            let mut b = good.clone();
            b[HEADER_LEN + offset] = value;
            assert_eq!(decode(&b), Err(DecodeError::InvalidField(field)));
        }
    }

    proptest! {
        #[test]
        fn random_referee_relays_round_trip(relay in arb_relay()) {
            let d = decode(&encode_referee(&relay, STAMP)).unwrap();
            prop_assert_eq!(d.body, Body::Referee(relay));
            prop_assert_eq!(d.sent_unix_us, STAMP);
        }
        #[test]
        fn random_relay_payloads_are_refused_or_valid(payload in proptest::collection::vec(any::<u8>(), 0..16)) {
            let mut b = encode_referee(&RefereeRelay::default(), 0);
            b.truncate(HEADER_LEN);
            b.extend_from_slice(&payload);
            fix_length(&mut b);
            match decode(&b) {
                // Anything accepted re-encodes to the same bytes: nothing was guessed.
                Ok(Datagram { body: Body::Referee(r), .. }) => prop_assert_eq!(encode_referee(&r, 0), b),
                Ok(other) => prop_assert!(false, "decoded as {:?}", other.body.kind()),
                Err(_) => {}
            }
        }
    }
}
