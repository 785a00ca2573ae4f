//! Team control from the basestation (thesis §6.1.1): the team colour, the
//! goal side, the formation (§3.2.1.4), the virtual ON/OFF switch of each
//! robot and a role fixed for tests. What the operator has set is sent to every robot it concerns, and
//! repeated, so a robot that missed a datagram or restarted converges; a
//! field the operator never touched keeps what the robot reports itself.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};
use touchline_agent::play::formation::{FormationLibrary, FormationName};
use touchline_agent::worldstate::{GoalColour, RobotId, RobotRecord, Role, TeamColour};
use touchline_net::codec::RobotSetup;

/// How often the set-up is repeated while nothing changes.
pub const RESEND_PERIOD: Duration = Duration::from_secs(1);

/// One operator action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlCommand {
    Team(TeamColour),
    Goal(GoalColour),
    /// `None`: every robot.
    Running {
        robot: Option<RobotId>,
        on: bool,
    },
    /// `None` lets the robot choose its role again.
    ForcedRole {
        robot: RobotId,
        role: Option<Role>,
    },
    /// The whole team plays this formation of the library.
    Formation(FormationName),
}

#[derive(Clone, Debug)]
pub struct TeamControl {
    sequence: u32,
    team: Option<TeamColour>,
    goal: Option<GoalColour>,
    formation: Option<FormationName>,
    /// The robots' formation library by index: what their records' formation means.
    formations: Vec<String>,
    /// ON/OFF for every robot, until a robot is switched on its own.
    all_running: Option<bool>,
    running: BTreeMap<RobotId, bool>,
    roles: BTreeMap<RobotId, Option<Role>>,
    last_sent: Option<Instant>,
}

impl Default for TeamControl {
    fn default() -> Self {
        Self::with_formations(FormationLibrary::builtin().names())
    }
}

impl TeamControl {
    /// Team control of robots whose formation library holds `formations`, in order.
    pub fn with_formations(formations: Vec<String>) -> Self {
        TeamControl {
            sequence: 0,
            team: None,
            goal: None,
            formation: None,
            formations,
            all_running: None,
            running: BTreeMap::new(),
            roles: BTreeMap::new(),
            last_sent: None,
        }
    }

    /// The formations the operator can pick, in the robots' library order.
    pub fn formations(&self) -> &[String] {
        &self.formations
    }

    /// The formation a robot's record says it plays, by name.
    pub fn formation_of(&self, record: &RobotRecord) -> Option<&str> {
        self.formations.get(usize::from(record.formation)).map(String::as_str)
    }

    pub fn apply(&mut self, command: ControlCommand) {
        match command {
            ControlCommand::Team(t) => self.team = Some(t),
            ControlCommand::Goal(g) => self.goal = Some(g),
            ControlCommand::Formation(f) => self.formation = Some(f),
            ControlCommand::Running { robot: None, on } => {
                self.all_running = Some(on);
                self.running.clear();
            }
            ControlCommand::Running { robot: Some(r), on } => {
                self.running.insert(r, on);
            }
            ControlCommand::ForcedRole { robot, role } => {
                self.roles.insert(robot, role);
            }
        }
        self.sequence = self.sequence.wrapping_add(1);
        // Changes go out at once.
        self.last_sent = None;
    }

    /// The team control that sent `setups` (each robot's newest): what a log
    /// replay shows, as if the operator had set every field it carries.
    pub fn replayed(setups: &[RobotSetup]) -> TeamControl {
        let Some(newest) = setups.iter().max_by_key(|s| s.sequence) else { return TeamControl::default() };
        TeamControl {
            sequence: newest.sequence.max(1),
            team: Some(newest.team),
            goal: Some(newest.goal),
            formation: newest.formation,
            running: setups.iter().map(|s| (s.robot, s.running)).collect(),
            roles: setups.iter().map(|s| (s.robot, s.forced_role)).collect(),
            ..TeamControl::default()
        }
    }

    /// Whether the operator has set anything yet: until then the station stays silent.
    pub fn is_active(&self) -> bool {
        self.sequence > 0
    }

    /// What robot `record.id` should be told, from what the operator set
    /// and, for the rest, what the robot says of itself.
    pub fn setup_for(&self, record: &RobotRecord) -> RobotSetup {
        let id = record.id;
        let own_role = record.flags.role_forced.then_some(record.role);
        RobotSetup {
            robot: id,
            sequence: self.sequence,
            team: self.team.unwrap_or(record.team),
            goal: self.goal.unwrap_or(record.goal),
            running: self.running.get(&id).copied().or(self.all_running).unwrap_or(record.flags.running),
            forced_role: self.roles.get(&id).copied().unwrap_or(own_role),
            formation: self
                .formation
                .or_else(|| self.formation_of(record).and_then(|name| FormationName::new(name).ok())),
        }
    }

    /// Whether the robot's record shows it took its set-up.
    pub fn taken(&self, record: &RobotRecord) -> bool {
        let want = self.setup_for(record);
        let role_ok = match want.forced_role {
            Some(role) => record.flags.role_forced && record.role == role,
            None => !record.flags.role_forced,
        };
        let formation_ok = want.formation.is_none_or(|f| self.formation_of(record) == Some(f.as_str()));
        record.team == want.team
            && record.goal == want.goal
            && record.flags.running == want.running
            && role_ok
            && formation_ok
    }

    /// Whether the set-up is due now: after a change, then every resend period.
    pub fn due(&mut self, now: Instant) -> bool {
        if !self.is_active() || self.last_sent.is_some_and(|t| now.duration_since(t) < RESEND_PERIOD) {
            return false;
        }
        self.last_sent = Some(now);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::worldstate::RobotFlags;

    fn record(id: RobotId) -> RobotRecord {
        RobotRecord {
            id,
            team: TeamColour::Cyan,
            goal: GoalColour::Yellow,
            role: Role::Striker,
            flags: RobotFlags { running: true, ..Default::default() },
            ..Default::default()
        }
    }

    #[test]
    fn untouched_fields_keep_what_the_robot_says() {
        let mut c = TeamControl::default();
        assert!(!c.is_active() && !c.due(Instant::now()));
        c.apply(ControlCommand::Goal(GoalColour::Blue));
        let s = c.setup_for(&record(2));
        assert_eq!((s.team, s.goal, s.running, s.forced_role), (TeamColour::Cyan, GoalColour::Blue, true, None));
        assert!(!c.taken(&record(2)));
        assert!(c.taken(&RobotRecord { goal: GoalColour::Blue, ..record(2) }));
    }

    #[test]
    fn a_replayed_control_sends_each_robot_what_the_log_says_it_was_sent() {
        let mut live = TeamControl::default();
        live.apply(ControlCommand::Goal(GoalColour::Blue));
        live.apply(ControlCommand::Running { robot: Some(2), on: false });
        live.apply(ControlCommand::ForcedRole { robot: 3, role: Some(Role::Goalie) });
        let sent: Vec<RobotSetup> = [2, 3].map(|id| live.setup_for(&record(id))).to_vec();
        let replayed = TeamControl::replayed(&sent);
        for id in [2, 3] {
            assert_eq!(replayed.setup_for(&record(id)), live.setup_for(&record(id)));
        }
        assert!(!TeamControl::replayed(&[]).is_active());
    }

    #[test]
    fn one_robot_switch_overrides_the_team_switch_until_the_next() {
        let mut c = TeamControl::default();
        c.apply(ControlCommand::Running { robot: None, on: false });
        c.apply(ControlCommand::Running { robot: Some(3), on: true });
        assert!(!c.setup_for(&record(2)).running);
        assert!(c.setup_for(&record(3)).running);
        c.apply(ControlCommand::Running { robot: None, on: false });
        assert!(!c.setup_for(&record(3)).running);
        let seq = c.setup_for(&record(3)).sequence;
        c.apply(ControlCommand::ForcedRole { robot: 3, role: Some(Role::Goalie) });
        let s = c.setup_for(&record(3));
        assert_eq!((s.forced_role, s.sequence), (Some(Role::Goalie), seq + 1));
        let took = RobotRecord {
            role: Role::Goalie,
            flags: RobotFlags { running: false, role_forced: true, ..Default::default() },
            ..record(3)
        };
        assert!(c.taken(&took));
    }

    #[test]
    fn a_formation_goes_by_name_and_is_taken_when_the_record_plays_it() {
        let mut c = TeamControl::default();
        assert_eq!(c.formations()[..3], ["2-1 diamond", "defensive 3-back", "attacking 1-2"]);
        // Untouched, the robot is told the formation it says it plays.
        c.apply(ControlCommand::Goal(GoalColour::Yellow));
        assert_eq!(c.setup_for(&record(2)).formation.map(|f| f.to_string()).as_deref(), Some("2-1 diamond"));
        assert!(c.taken(&record(2)));
        c.apply(ControlCommand::Formation(FormationName::new("attacking 1-2").unwrap()));
        assert_eq!(c.setup_for(&record(2)).formation.unwrap().as_str(), "attacking 1-2");
        assert!(!c.taken(&record(2)));
        assert!(c.taken(&RobotRecord { formation: 2, ..record(2) }));
        // A name the robots' library lacks is never shown as taken.
        c.apply(ControlCommand::Formation(FormationName::new("wall").unwrap()));
        assert!((0..=255).all(|i| !c.taken(&RobotRecord { formation: i, ..record(2) })));
    }

    #[test]
    fn changes_go_out_at_once_then_every_second() {
        let mut c = TeamControl::default();
        let t0 = Instant::now();
        c.apply(ControlCommand::Team(TeamColour::Magenta));
        assert!(c.due(t0));
        assert!(!c.due(t0 + Duration::from_millis(500)));
        assert!(c.due(t0 + Duration::from_millis(1000)));
        c.apply(ControlCommand::Team(TeamColour::Cyan));
        assert!(c.due(t0 + Duration::from_millis(1100)));
    }
}
