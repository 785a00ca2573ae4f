//! The basestation's set-up of one robot or all (kind 7; thesis §6.1.1,
//! team control): colours, ON/OFF, a fixed role, a formation.

use touchline_agent::play::formation::{FormationName, MAX_FORMATION_NAME};
use touchline_agent::worldstate::{GoalColour, RobotId, Role, TeamColour};

use super::frame::{DecodeError, Kind};
use super::wire::{Reader, Writer, bit, goal_code, goal_from_code, team_code, team_from_code};

const SETUP_FLAG_RUNNING: u8 = 1 << 0;
/// No fixed role: the robot chooses its own.
const SETUP_NO_ROLE: u8 = 0xFF;

/// The basestation's set-up of a robot (thesis §6.1.1, team control): the
/// team colour, the goal it defends, the virtual ON/OFF switch and a role
/// fixed for tests. The station repeats it, so `sequence` lets a robot
/// keep only the newest.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotSetup {
    /// The robot it is meant for; [`ALL_ROBOTS`] for every robot.
    pub robot: RobotId,
    /// Rises with each change the station makes.
    pub sequence: u32,
    pub team: TeamColour,
    pub goal: GoalColour,
    pub running: bool,
    pub forced_role: Option<Role>,
    /// The formation to play, by name; `None` keeps the robot's own.
    pub formation: Option<FormationName>,
}

/// [`RobotSetup::robot`] for a set-up meant for the whole team.
pub const ALL_ROBOTS: RobotId = 0;

/// Encodes a robot set-up.
pub fn encode_setup(setup: &RobotSetup, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Setup, sent_unix_us);
    w.u8(setup.robot);
    w.u32(setup.sequence);
    w.u8(team_code(setup.team));
    w.u8(goal_code(setup.goal));
    w.u8(bit(setup.running, SETUP_FLAG_RUNNING));
    w.u8(setup.forced_role.map_or(SETUP_NO_ROLE, Role::code));
    // Length-prefixed UTF-8; length 0 is "keep your own".
    let name = setup.formation.as_ref().map_or("", FormationName::as_str);
    w.u8(name.len() as u8);
    for &b in name.as_bytes() {
        w.u8(b);
    }
    w.finish()
}

pub(super) fn read_setup(r: &mut Reader<'_>) -> Result<RobotSetup, DecodeError> {
    let robot = r.u8("setup.robot")?;
    let sequence = r.u32("setup.sequence")?;
    let team = team_from_code(r.u8("setup.team")?).ok_or(DecodeError::InvalidField("setup.team"))?;
    let goal = goal_from_code(r.u8("setup.goal")?).ok_or(DecodeError::InvalidField("setup.goal"))?;
    let flags = r.flags("setup.flags", SETUP_FLAG_RUNNING)?;
    let forced_role = match r.u8("setup.forced_role")? {
        SETUP_NO_ROLE => None,
        code => Some(Role::from_code(code).ok_or(DecodeError::InvalidField("setup.forced_role"))?),
    };
    let len = usize::from(r.u8("setup.formation")?);
    if len > MAX_FORMATION_NAME {
        return Err(DecodeError::InvalidField("setup.formation"));
    }
    let mut name = Vec::with_capacity(len);
    for _ in 0..len {
        name.push(r.u8("setup.formation")?);
    }
    let formation = match len {
        0 => None,
        _ => {
            let text = std::str::from_utf8(&name).map_err(|_| DecodeError::InvalidField("setup.formation"))?;
            Some(FormationName::new(text).map_err(|_| DecodeError::InvalidField("setup.formation"))?)
        }
    };
    Ok(RobotSetup { robot, sequence, team, goal, running: flags & SETUP_FLAG_RUNNING != 0, forced_role, formation })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::frame::VERSION_OFFSET;
    use crate::codec::tests::{STAMP, fix_length};
    use crate::codec::{Body, Datagram, HEADER_LEN, decode};
    use proptest::prelude::*;

    fn arb_setup() -> impl Strategy<Value = RobotSetup> {
        (
            any::<u8>(),
            any::<u32>(),
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
            proptest::option::of(prop::sample::select(Role::ALL.to_vec())),
            proptest::option::of("[a-z0-9 é-]{1,16}"),
        )
            .prop_map(|(robot, sequence, magenta, blue, running, forced_role, formation)| RobotSetup {
                robot,
                sequence,
                team: if magenta { TeamColour::Magenta } else { TeamColour::Cyan },
                goal: if blue { GoalColour::Blue } else { GoalColour::Yellow },
                running,
                forced_role,
                formation: formation.map(|n| FormationName::new(&n).unwrap()),
            })
    }

    #[test]
    fn a_setup_carries_its_formation_by_name_and_refuses_a_bad_one() {
        let name = FormationName::new(&"f".repeat(MAX_FORMATION_NAME)).unwrap();
        let setup = RobotSetup {
            robot: 2,
            sequence: 9,
            team: TeamColour::Cyan,
            goal: GoalColour::Yellow,
            running: true,
            forced_role: None,
            formation: Some(name),
        };
        let good = encode_setup(&setup, STAMP);
        assert_eq!(decode(&good).unwrap().body, Body::Setup(setup));
        // The name's length byte follows the 9 bytes before it.
        let at = HEADER_LEN + 9;
        let mut b = good.clone();
        b[at] = (MAX_FORMATION_NAME + 1) as u8;
        b.push(b'f');
        fix_length(&mut b);
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("setup.formation")));
        let mut b = good.clone();
        b[at + 1] = 0xFF;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("setup.formation")));
        // A set-up of the version before formations is refused, not misread.
        let mut b = good;
        b[VERSION_OFFSET] = 4;
        assert_eq!(decode(&b), Err(DecodeError::UnsupportedVersion { got: 4 }));
    }

    proptest! {
        #[test]
        fn random_setups_round_trip(setup in arb_setup()) {
            let d = decode(&encode_setup(&setup, STAMP)).unwrap();
            prop_assert_eq!(d.body, Body::Setup(setup));
        }
        #[test]
        fn random_setup_payloads_are_refused_or_valid(payload in proptest::collection::vec(any::<u8>(), 0..48)) {
            let setup = RobotSetup {
                robot: 0,
                sequence: 0,
                team: TeamColour::Cyan,
                goal: GoalColour::Yellow,
                running: false,
                forced_role: None,
                formation: None,
            };
            let mut b = encode_setup(&setup, 0);
            b.truncate(HEADER_LEN);
            b.extend_from_slice(&payload);
            fix_length(&mut b);
            match decode(&b) {
                Ok(Datagram { body: Body::Setup(s), .. }) => prop_assert_eq!(encode_setup(&s, 0), b),
                Ok(other) => prop_assert!(false, "decoded as {:?}", other.body.kind()),
                Err(_) => {}
            }
        }
    }
}
