//! The SPL referee simulator: a GameController state machine that walks a
//! whole game (DESIGN.md "SPL GameController"; thesis §3.1.2: the
//! referees' GameController sends their calls straight to the robots, whose
//! GCWatcher process listens, §5.1). It stands in for GameController3.
//!
//! INITIAL → STANDBY → READY → SET → PLAYING, with penalties issued and
//! lifted, goals (back to READY, the other team kicks off), the set plays, the
//! half's end (FINISHED, half-time) and the second half, then FINISHED for
//! good. Time is an input ([`GameControllerSimulator::advance`]); the
//! scripted events and the operator's steps (the transitions a real
//! GameController waits for a human to make) happen by themselves in auto
//! mode, and any of them can be commanded by hand (the GUI's buttons) with
//! [`GameControllerSimulator::command`]. The clocks count whole
//! milliseconds, so a game replays exactly for the same inputs.

use serde::{Deserialize, Serialize};

use crate::referee::gamecontroller::{
    Colour, ControlPacket, GamePhase, GcVersion, MAX_PLAYERS, Penalty, RobotInfo, SetPlay, State, TeamInfo,
};

/// One of the two teams the simulator referees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimTeamParams {
    pub number: u8,
    pub field_player_colour: Colour,
    pub goalkeeper_colour: Colour,
    /// Player number of the goalkeeper.
    pub goalkeeper: u8,
}

/// The game the simulator runs; durations in seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GameSimParams {
    /// The control-packet version the simulator speaks.
    pub version: GcVersion,
    pub players_per_team: u8,
    pub teams: [SimTeamParams; 2],
    /// Index (0 or 1) of the team that kicks off the first half; the other
    /// one kicks off the second.
    pub first_kickoff: usize,
    pub competition_phase: u8,
    pub competition_type: u8,
    /// Playing time of one half.
    pub half_duration: f64,
    /// INITIAL lasts this long in auto mode.
    pub initial_duration: f64,
    /// STANDBY lasts this long in auto mode; 0 skips it.
    pub standby_duration: f64,
    /// READY's countdown; SET follows when it runs out.
    pub ready_duration: f64,
    /// SET lasts this long in auto mode.
    pub set_duration: f64,
    /// After a kick-off, the kicking team is announced this long in PLAYING.
    pub kickoff_duration: f64,
    /// A set play's countdown while PLAYING.
    pub set_play_duration: f64,
    /// How long a penalised robot stays out.
    pub penalty_duration: f64,
    /// FINISHED after the first half lasts this long in auto mode.
    pub half_time_duration: f64,
    pub message_budget: u16,
    /// Whether the operator's steps and the script run by themselves.
    pub auto: bool,
    /// Events in playing time; each fires once, while PLAYING.
    pub script: Vec<ScriptEvent>,
}

/// A command at a time of a half.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptEvent {
    /// 1 or 2.
    pub half: u8,
    /// Seconds of playing time into the half.
    pub at: f64,
    pub command: SimCommand,
}

/// What the operator (or the script) can do. `team` is 0 or 1, the order of
/// [`GameSimParams::teams`]; `player` is the player number, from 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SimCommand {
    /// Jump to a state. INITIAL from the first half's FINISHED starts the
    /// second half.
    SetState(State),
    /// `team` scored: READY, and the other team kicks off.
    Goal {
        team: usize,
    },
    /// A set play for `team` while PLAYING (PENALTY_KICK goes through READY
    /// and SET); NONE ends the one under way.
    SetPlay {
        team: usize,
        set_play: SetPlay,
    },
    Penalise {
        team: usize,
        player: u8,
        penalty: Penalty,
    },
    Unpenalise {
        team: usize,
        player: u8,
    },
    /// Turns auto mode on or off.
    SetAuto(bool),
    /// Names the team that kicks off (or takes the set play) next.
    KickingTeam {
        team: usize,
    },
    /// Restarts the first or the second half from INITIAL with its full
    /// clock, the scores kept; a half already under way starts again.
    Half {
        first: bool,
    },
}

/// Why the simulator refused a command or its parameters.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SimError {
    #[error("no team {0}: teams are 0 and 1")]
    NoSuchTeam(usize),
    #[error("no player {player}: players are 1..={players}")]
    NoSuchPlayer { player: u8, players: u8 },
    #[error("{0:?} is not a penalty to give")]
    NotAPenalty(Penalty),
    #[error("{what} only while PLAYING (the game is {state:?})")]
    NotPlaying { what: &'static str, state: State },
    #[error("the game is over")]
    GameOver,
    #[error("invalid game parameters: {0}")]
    Params(String),
}

/// One robot slot's penalty and its clock.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Slot {
    penalty: Penalty,
    left_ms: i64,
}

/// The simulated GameController.
#[derive(Clone, Debug)]
pub struct GameControllerSimulator {
    params: GameSimParams,
    state: State,
    set_play: SetPlay,
    kicking: Option<usize>,
    first_half: bool,
    half_left_ms: i64,
    half_elapsed_ms: i64,
    /// The half's first kick-off has been taken: from then on its clock
    /// runs in READY and SET too (after goals), as GameController3's does.
    half_started: bool,
    /// The state's countdown (READY, a set play, half-time); 0 when none.
    secondary_ms: i64,
    /// Time left before auto mode takes the operator's next step.
    state_left_ms: i64,
    slots: [[Slot; MAX_PLAYERS]; 2],
    score: [u8; 2],
    /// Team messages each team has sent, as heard.
    messages_heard: [u64; 2],
    now_ms: Option<i64>,
    packet_number: u8,
    next_script: usize,
    auto: bool,
}

fn ms(seconds: f64) -> i64 {
    (seconds * 1000.0).round() as i64
}

/// Whole seconds left, rounded up, as the GameController shows them.
fn secs(left_ms: i64) -> i64 {
    (left_ms.max(0) + 999) / 1000
}

impl GameSimParams {
    /// Checks everything a game needs; the error names the bad value.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |m: String| Err(SimError::Params(m));
        if self.players_per_team == 0 || usize::from(self.players_per_team) > MAX_PLAYERS {
            return bad(format!("players_per_team {} is not 1..={MAX_PLAYERS}", self.players_per_team));
        }
        if self.teams[0].number == self.teams[1].number || self.teams.iter().any(|t| t.number == 255) {
            return bad("team numbers must differ and not be 255 (no team)".into());
        }
        if let Some(t) = self.teams.iter().find(|t| t.goalkeeper == 0 || t.goalkeeper > self.players_per_team) {
            return bad(format!("team {}: goalkeeper {} is not a player", t.number, t.goalkeeper));
        }
        if self.first_kickoff > 1 {
            return bad(format!("first_kickoff {} is not 0 or 1", self.first_kickoff));
        }
        let durations = [
            ("half_duration", self.half_duration, 1.0, f64::from(i16::MAX)),
            ("initial_duration", self.initial_duration, 0.0, 3600.0),
            ("standby_duration", self.standby_duration, 0.0, 3600.0),
            ("ready_duration", self.ready_duration, 0.001, f64::from(i16::MAX)),
            ("set_duration", self.set_duration, 0.0, 3600.0),
            ("kickoff_duration", self.kickoff_duration, 0.0, f64::from(i16::MAX)),
            ("set_play_duration", self.set_play_duration, 0.001, f64::from(i16::MAX)),
            ("penalty_duration", self.penalty_duration, 0.001, 255.0),
            ("half_time_duration", self.half_time_duration, 0.0, f64::from(i16::MAX)),
        ];
        for (name, v, lo, hi) in durations {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return bad(format!("{name} {v} s is not in {lo}..={hi}"));
            }
        }
        for (i, e) in self.script.iter().enumerate() {
            if !(matches!(e.half, 1 | 2) && e.at.is_finite() && (0.0..self.half_duration).contains(&e.at)) {
                return bad(format!("script event {i}: half {} at {} s is not within a half", e.half, e.at));
            }
            self.check_command(&e.command).map_err(|err| SimError::Params(format!("script event {i}: {err}")))?;
        }
        Ok(())
    }

    fn check_command(&self, c: &SimCommand) -> Result<(), SimError> {
        let team = |t: usize| if t < 2 { Ok(()) } else { Err(SimError::NoSuchTeam(t)) };
        let player = |p: u8| {
            if (1..=self.players_per_team).contains(&p) {
                Ok(())
            } else {
                Err(SimError::NoSuchPlayer { player: p, players: self.players_per_team })
            }
        };
        match *c {
            SimCommand::SetState(_) | SimCommand::SetAuto(_) | SimCommand::Half { .. } => Ok(()),
            SimCommand::Goal { team: t }
            | SimCommand::SetPlay { team: t, .. }
            | SimCommand::KickingTeam { team: t } => team(t),
            SimCommand::Penalise { team: t, player: p, penalty } => {
                team(t)?;
                player(p)?;
                if matches!(penalty, Penalty::NONE | Penalty::SUBSTITUTE) {
                    return Err(SimError::NotAPenalty(penalty));
                }
                Ok(())
            }
            SimCommand::Unpenalise { team: t, player: p } => team(t).and(player(p)),
        }
    }
}

impl GameControllerSimulator {
    /// A game in INITIAL before the first half; the script is taken in time
    /// order.
    pub fn new(params: &GameSimParams) -> Result<Self, SimError> {
        params.validate()?;
        let mut params = params.clone();
        params.script.sort_by(|a, b| (a.half, a.at).partial_cmp(&(b.half, b.at)).unwrap_or(std::cmp::Ordering::Equal));
        let players = usize::from(params.players_per_team);
        let mut row = [Slot { penalty: Penalty::SUBSTITUTE, left_ms: 0 }; MAX_PLAYERS];
        for s in row.iter_mut().take(players) {
            s.penalty = Penalty::NONE;
        }
        let mut sim = Self {
            state: State::INITIAL,
            set_play: SetPlay::NONE,
            kicking: Some(params.first_kickoff),
            first_half: true,
            half_left_ms: ms(params.half_duration),
            half_elapsed_ms: 0,
            half_started: false,
            secondary_ms: 0,
            state_left_ms: ms(params.initial_duration),
            slots: [row; 2],
            score: [0; 2],
            messages_heard: [0; 2],
            now_ms: None,
            packet_number: 0,
            next_script: 0,
            auto: params.auto,
            params,
        };
        sim.settle();
        Ok(sim)
    }

    pub fn params(&self) -> &GameSimParams {
        &self.params
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn auto(&self) -> bool {
        self.auto
    }

    pub fn score(&self) -> [u8; 2] {
        self.score
    }

    /// Whether the second half has finished.
    pub fn game_over(&self) -> bool {
        self.state == State::FINISHED && !self.first_half
    }

    /// Runs the game up to `now_s`. The first call only sets the clock;
    /// time that does not move forward changes nothing.
    pub fn advance(&mut self, now_s: f64) {
        if !now_s.is_finite() {
            return;
        }
        let now = ms(now_s);
        let Some(before) = self.now_ms else {
            self.now_ms = Some(now);
            return;
        };
        if now <= before {
            return;
        }
        let mut left = now - before;
        // Each step ends at the next clock boundary, so a transition happens
        // at its own time however coarse the calls are.
        while left > 0 {
            let step = self.next_boundary_ms().map_or(left, |b| b.min(left));
            self.run_clocks(step);
            left -= step;
            self.settle();
        }
        self.now_ms = Some(now);
    }

    /// Applies an operator's command at the current time.
    pub fn command(&mut self, c: &SimCommand) -> Result<(), SimError> {
        self.params.check_command(c)?;
        if self.game_over() && !matches!(c, SimCommand::SetAuto(_) | SimCommand::Half { .. }) {
            return Err(SimError::GameOver);
        }
        let state = self.state;
        let playing = |what| if state == State::PLAYING { Ok(()) } else { Err(SimError::NotPlaying { what, state }) };
        match *c {
            SimCommand::SetAuto(on) => self.auto = on,
            SimCommand::SetState(State::INITIAL) if self.state == State::FINISHED => self.start_second_half(),
            SimCommand::SetState(s) => {
                self.set_play = SetPlay::NONE;
                self.enter(s);
            }
            SimCommand::Goal { team } => {
                playing("a goal")?;
                self.score[team] = self.score[team].saturating_add(1);
                self.kicking = Some(1 - team);
                self.set_play = SetPlay::NONE;
                self.enter(State::READY);
            }
            SimCommand::SetPlay { set_play: SetPlay::NONE, .. } => {
                self.set_play = SetPlay::NONE;
                if self.state == State::PLAYING {
                    self.secondary_ms = 0;
                }
            }
            SimCommand::SetPlay { team, set_play } => {
                playing("a set play")?;
                self.kicking = Some(team);
                self.set_play = set_play;
                if set_play == SetPlay::PENALTY_KICK {
                    self.enter(State::READY);
                } else {
                    self.secondary_ms = ms(self.params.set_play_duration);
                }
            }
            SimCommand::Penalise { team, player, penalty } => {
                self.slots[team][usize::from(player - 1)] = Slot { penalty, left_ms: ms(self.params.penalty_duration) };
            }
            SimCommand::Unpenalise { team, player } => {
                self.slots[team][usize::from(player - 1)] = Slot { penalty: Penalty::NONE, left_ms: 0 };
            }
            SimCommand::KickingTeam { team } => self.kicking = Some(team),
            SimCommand::Half { first: false } => self.start_second_half(),
            SimCommand::Half { first: true } => self.start_first_half(),
        }
        self.settle();
        Ok(())
    }

    /// Counts team messages heard from team `team` (0 or 1); the real
    /// GameController listens on the team ports and does the same.
    pub fn hear_messages(&mut self, team: usize, count: u64) {
        if let Some(n) = self.messages_heard.get_mut(team) {
            *n = n.saturating_add(count);
        }
    }

    /// Team messages team `team` may still send.
    pub fn message_budget(&self, team: usize) -> u16 {
        let heard = self.messages_heard.get(team).copied().unwrap_or(0);
        let left = u64::from(self.params.message_budget).saturating_sub(heard);
        u16::try_from(left).unwrap_or(u16::MAX)
    }

    /// The control packet of the current state, with the current packet number.
    pub fn packet(&self) -> ControlPacket {
        let team = |i: usize| {
            let t = &self.params.teams[i];
            let version = self.params.version;
            let mut players = [RobotInfo::new(Penalty::NONE, 0, version); MAX_PLAYERS];
            for (p, s) in players.iter_mut().zip(&self.slots[i]) {
                let shown = if matches!(s.penalty, Penalty::NONE | Penalty::SUBSTITUTE) { 0 } else { secs(s.left_ms) };
                *p = RobotInfo::new(s.penalty, u8::try_from(shown).unwrap_or(u8::MAX), version);
            }
            TeamInfo {
                team_number: t.number,
                field_player_colour: t.field_player_colour,
                goalkeeper_colour: t.goalkeeper_colour,
                goalkeeper: t.goalkeeper,
                score: self.score[i],
                penalty_shot: 0,
                single_shots: 0,
                message_budget: self.message_budget(i),
                players,
            }
        };
        let clamp = |v: i64| i16::try_from(v).unwrap_or(i16::MAX);
        let version = self.params.version;
        ControlPacket {
            version,
            packet_number: self.packet_number,
            players_per_team: self.params.players_per_team,
            competition_phase: (!version.is_hsl()).then_some(self.params.competition_phase),
            stopped: version.is_hsl().then_some(false),
            competition_type: self.params.competition_type,
            game_phase: GamePhase::NORMAL,
            state: self.state,
            set_play: self.set_play,
            first_half: self.first_half,
            kicking_team: self.kicking.map(|k| self.params.teams[k].number),
            secs_remaining: clamp(secs(self.half_left_ms)),
            secondary_time: clamp(secs(self.secondary_ms)),
            teams: [team(0), team(1)],
        }
    }

    /// The packet to send now; the one after it carries the next number
    /// (from 0, as GameController3 counts).
    pub fn next_packet(&mut self) -> ControlPacket {
        let p = self.packet();
        self.packet_number = self.packet_number.wrapping_add(1);
        p
    }

    /// Whether the half's clock runs now.
    fn clock_runs(&self) -> bool {
        self.state == State::PLAYING || (self.half_started && matches!(self.state, State::READY | State::SET))
    }

    fn penalty_clocks_run(&self) -> bool {
        matches!(self.state, State::STANDBY | State::READY | State::SET | State::PLAYING)
    }

    /// Milliseconds to the nearest clock that will run out, if any runs.
    fn next_boundary_ms(&self) -> Option<i64> {
        let mut next: Option<i64> = None;
        let mut consider = |v: i64| {
            if v > 0 {
                next = Some(next.map_or(v, |n| n.min(v)));
            }
        };
        consider(self.secondary_ms);
        if self.auto && matches!(self.state, State::INITIAL | State::STANDBY | State::SET) {
            consider(self.state_left_ms);
        }
        if self.clock_runs() {
            consider(self.half_left_ms);
        }
        if self.state == State::PLAYING
            && self.auto
            && let Some(e) = self.pending_script()
        {
            consider(ms(e.at) - self.half_elapsed_ms);
        }
        if self.penalty_clocks_run() {
            for s in self.slots.iter().flatten() {
                consider(s.left_ms);
            }
        }
        next
    }

    fn pending_script(&self) -> Option<&ScriptEvent> {
        self.params.script.get(self.next_script).filter(|e| e.half == if self.first_half { 1 } else { 2 })
    }

    fn run_clocks(&mut self, step: i64) {
        let down = |v: &mut i64| *v = (*v - step).max(0);
        down(&mut self.secondary_ms);
        down(&mut self.state_left_ms);
        if self.clock_runs() {
            down(&mut self.half_left_ms);
            self.half_elapsed_ms += step;
        }
        if self.penalty_clocks_run() {
            for s in self.slots.iter_mut().flatten() {
                down(&mut s.left_ms);
            }
        }
    }

    /// Takes every transition that is due now.
    fn settle(&mut self) {
        // Each pass takes at most one transition; a game has far fewer due at once.
        for _ in 0..64 {
            if !self.transition() {
                return;
            }
        }
    }

    fn transition(&mut self) -> bool {
        if self.penalty_clocks_run() {
            for s in self.slots.iter_mut().flatten() {
                if s.left_ms == 0 && !matches!(s.penalty, Penalty::NONE | Penalty::SUBSTITUTE) {
                    s.penalty = Penalty::NONE;
                }
            }
        }
        let waited = self.auto && self.state_left_ms == 0;
        if self.clock_runs() && self.half_left_ms == 0 {
            self.enter(State::FINISHED);
            return true;
        }
        match self.state {
            State::INITIAL if waited => {
                let next = if self.params.standby_duration > 0.0 { State::STANDBY } else { State::READY };
                self.enter(next);
            }
            State::STANDBY if waited => self.enter(State::READY),
            State::READY if self.secondary_ms == 0 => self.enter(State::SET),
            State::SET if waited => self.enter(State::PLAYING),
            // A kick-off's or set play's time is over: anyone may play the ball.
            State::PLAYING if self.secondary_ms == 0 && (self.set_play != SetPlay::NONE || self.kicking.is_some()) => {
                self.set_play = SetPlay::NONE;
                self.kicking = None;
            }
            State::PLAYING if self.auto && self.pending_script().is_some_and(|e| ms(e.at) <= self.half_elapsed_ms) => {
                let command = self.params.script[self.next_script].command.clone();
                self.next_script += 1;
                // The script was checked against the parameters and fires
                // only while PLAYING, so nothing in it can be refused here.
                let _ = self.command(&command);
            }
            State::FINISHED if self.first_half && self.auto && self.secondary_ms == 0 => self.start_second_half(),
            _ => return false,
        }
        true
    }

    fn enter(&mut self, state: State) {
        self.state = state;
        self.secondary_ms = 0;
        self.state_left_ms = 0;
        match state {
            State::INITIAL => self.state_left_ms = ms(self.params.initial_duration),
            State::STANDBY => self.state_left_ms = ms(self.params.standby_duration),
            State::READY => self.secondary_ms = ms(self.params.ready_duration),
            State::SET => self.state_left_ms = ms(self.params.set_duration),
            State::PLAYING => {
                self.half_started = true;
                self.secondary_ms = if self.set_play == SetPlay::PENALTY_KICK {
                    ms(self.params.set_play_duration)
                } else if self.kicking.is_some() {
                    ms(self.params.kickoff_duration)
                } else {
                    0
                };
            }
            State::FINISHED => {
                self.set_play = SetPlay::NONE;
                self.kicking = None;
                if self.first_half {
                    self.secondary_ms = ms(self.params.half_time_duration);
                }
            }
        }
    }

    fn start_first_half(&mut self) {
        self.first_half = true;
        self.half_left_ms = ms(self.params.half_duration);
        self.half_elapsed_ms = 0;
        self.half_started = false;
        self.set_play = SetPlay::NONE;
        self.kicking = Some(self.params.first_kickoff);
        self.next_script = 0;
        self.enter(State::INITIAL);
    }

    fn start_second_half(&mut self) {
        self.first_half = false;
        self.half_left_ms = ms(self.params.half_duration);
        self.half_elapsed_ms = 0;
        self.half_started = false;
        self.set_play = SetPlay::NONE;
        self.kicking = Some(1 - self.params.first_kickoff);
        for s in self.slots.iter_mut().flatten() {
            if s.penalty != Penalty::SUBSTITUTE {
                *s = Slot { penalty: Penalty::NONE, left_ms: 0 };
            }
        }
        // Events of the first half that never fired stay unfired.
        while self.params.script.get(self.next_script).is_some_and(|e| e.half == 1) {
            self.next_script += 1;
        }
        self.enter(State::INITIAL);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::referee::gamecontroller_link::GameControllerParams;

    fn game() -> GameSimParams {
        GameControllerParams::builtin().game
    }

    fn manual() -> GameControllerSimulator {
        GameControllerSimulator::new(&GameSimParams { auto: false, script: Vec::new(), ..game() }).unwrap()
    }

    #[test]
    fn the_operator_names_the_kicking_team_and_picks_the_half() {
        let mut sim = manual();
        sim.advance(0.0);
        sim.command(&SimCommand::KickingTeam { team: 1 }).unwrap();
        assert_eq!(sim.packet().kicking_team, Some(game().teams[1].number));
        assert_eq!(sim.command(&SimCommand::KickingTeam { team: 2 }), Err(SimError::NoSuchTeam(2)));
        sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
        sim.advance(30.0);
        sim.command(&SimCommand::Half { first: false }).unwrap();
        let p = sim.packet();
        assert_eq!((p.state, p.first_half), (State::INITIAL, false));
        assert_eq!(i64::from(p.secs_remaining), game().half_duration as i64);
        // The second half is kicked off by the other team.
        assert_eq!(p.kicking_team, Some(game().teams[1 - game().first_kickoff].number));
        sim.command(&SimCommand::SetState(State::FINISHED)).unwrap();
        assert!(sim.game_over());
        // Even a finished game can be played again from its first half.
        sim.command(&SimCommand::Half { first: true }).unwrap();
        assert_eq!((sim.state(), sim.packet().first_half), (State::INITIAL, true));
    }

    #[test]
    fn each_team_message_heard_comes_off_that_teams_budget_only() {
        let mut sim = manual();
        let full = game().message_budget;
        sim.hear_messages(0, 7);
        sim.hear_messages(0, 3);
        sim.hear_messages(5, 1000);
        let p = sim.packet();
        assert_eq!(p.teams[0].message_budget, full - 10);
        assert_eq!(p.teams[1].message_budget, full);
        // A budget spent stays at zero.
        sim.hear_messages(1, u64::from(full) + 50);
        assert_eq!(sim.packet().teams[1].message_budget, 0);
    }

    /// (state, set play, first half) each time one of them changes.
    fn walk(sim: &mut GameControllerSimulator, step: f64, until: f64) -> Vec<(State, SetPlay, bool)> {
        let mut seen: Vec<(State, SetPlay, bool)> = Vec::new();
        let n = (until / step).round() as i64;
        for i in 0..=n {
            sim.advance(i as f64 * step);
            let p = sim.packet();
            let now = (p.state, p.set_play, p.first_half);
            if seen.last() != Some(&now) {
                seen.push(now);
            }
        }
        seen
    }

    #[test]
    fn the_builtin_script_walks_a_whole_game() {
        use SetPlay as P;
        use State as S;
        let mut sim = GameControllerSimulator::new(&game()).unwrap();
        let seen = walk(&mut sim, 0.1, 1600.0);
        let first = [
            (S::INITIAL, P::NONE),
            (S::STANDBY, P::NONE),
            (S::READY, P::NONE),
            (S::SET, P::NONE),
            (S::PLAYING, P::NONE),
            (S::PLAYING, P::KICK_IN),
            (S::PLAYING, P::NONE),
            // The goal at 200 s.
            (S::READY, P::NONE),
            (S::SET, P::NONE),
            (S::PLAYING, P::NONE),
            (S::PLAYING, P::GOAL_KICK),
            (S::PLAYING, P::NONE),
            (S::PLAYING, P::CORNER_KICK),
            (S::PLAYING, P::NONE),
            (S::FINISHED, P::NONE),
        ];
        let second = [
            (S::INITIAL, P::NONE),
            (S::STANDBY, P::NONE),
            (S::READY, P::NONE),
            (S::SET, P::NONE),
            (S::PLAYING, P::NONE),
            (S::PLAYING, P::PUSHING_FREE_KICK),
            (S::PLAYING, P::NONE),
            (S::READY, P::PENALTY_KICK),
            (S::SET, P::PENALTY_KICK),
            (S::PLAYING, P::PENALTY_KICK),
            (S::PLAYING, P::NONE),
            (S::READY, P::NONE),
            (S::SET, P::NONE),
            (S::PLAYING, P::NONE),
            (S::FINISHED, P::NONE),
        ];
        let expected: Vec<_> =
            first.iter().map(|&(s, p)| (s, p, true)).chain(second.iter().map(|&(s, p)| (s, p, false))).collect();
        assert_eq!(seen, expected);
        assert!(sim.game_over());
        assert_eq!(sim.score(), [1, 1]);
        let p = sim.packet();
        assert_eq!((p.teams[0].score, p.teams[1].score, p.secs_remaining), (1, 1, 0));
    }

    #[test]
    fn the_game_ends_exactly_when_its_durations_add_up() {
        // Each half: initial 5 + standby 5 + ready 45 + set 5, then the 600-s
        // clock, which runs on through READY and SET after goals and penalty
        // kicks; 60 s of half-time.
        let end = 660.0 + 60.0 + 660.0;
        let mut sim = GameControllerSimulator::new(&game()).unwrap();
        sim.advance(0.0);
        sim.advance(end - 0.001);
        assert!(!sim.game_over());
        assert_eq!(sim.packet().secs_remaining, 1);
        sim.advance(end);
        assert!(sim.game_over());
    }

    #[test]
    fn coarse_and_fine_time_steps_give_the_same_game() {
        let mut fine = GameControllerSimulator::new(&game()).unwrap();
        let mut coarse = GameControllerSimulator::new(&game()).unwrap();
        fine.advance(0.0);
        coarse.advance(0.0);
        for k in 1..=22 {
            let t = f64::from(k) * 73.0;
            for i in 1..=7300 {
                fine.advance(t - 73.0 + f64::from(i) * 0.01);
            }
            coarse.advance(t);
            assert_eq!(fine.packet(), coarse.packet(), "at {t} s");
        }
    }

    #[test]
    fn kickoff_goes_to_the_team_that_conceded_and_swaps_at_half_time() {
        let mut sim = GameControllerSimulator::new(&game()).unwrap();
        let teams = game().teams;
        sim.advance(0.0);
        assert_eq!(sim.packet().kicking_team, Some(teams[0].number));
        // Kick-off at 60 s: announced for 10 s of PLAYING, then free play.
        sim.advance(60.0);
        let p = sim.packet();
        assert_eq!((p.state, p.kicking_team, p.secondary_time), (State::PLAYING, Some(teams[0].number), 10));
        sim.advance(70.0);
        assert_eq!((sim.packet().kicking_team, sim.packet().secondary_time), (None, 0));
        // The script's goal for team 0 at 200 s of play (60 s before play).
        sim.advance(60.0 + 200.0);
        let p = sim.packet();
        assert_eq!((p.state, p.kicking_team, p.teams[0].score), (State::READY, Some(teams[1].number), 1));
        assert_eq!(p.secondary_time, 45);
        // The clock runs on in READY after a goal.
        sim.advance(270.0);
        assert_eq!(sim.packet().secs_remaining, 600 - 210);
        sim.advance(660.0);
        let p = sim.packet();
        assert_eq!((p.state, p.kicking_team, p.secondary_time), (State::FINISHED, None, 60));
        sim.advance(720.0);
        let p = sim.packet();
        assert_eq!((p.state, p.first_half, p.kicking_team), (State::INITIAL, false, Some(teams[1].number)));
        assert_eq!(p.secs_remaining, 600);
    }

    #[test]
    fn penalties_count_down_and_lift() {
        let mut sim = GameControllerSimulator::new(&game()).unwrap();
        sim.advance(0.0);
        // Scripted at 60 s of play: robot 3 of team 1, pushing.
        sim.advance(60.0 + 60.0);
        let robot = |sim: &GameControllerSimulator| sim.packet().teams[1].players[2];
        assert_eq!(robot(&sim), RobotInfo { penalty: Penalty::PLAYER_PUSHING, secs_till_unpenalised: 45 });
        sim.advance(120.0 + 10.5);
        assert_eq!(robot(&sim).secs_till_unpenalised, 35);
        sim.advance(120.0 + 45.0);
        assert_eq!(robot(&sim), RobotInfo { penalty: Penalty::NONE, secs_till_unpenalised: 0 });
        // Unused slots are substitutes.
        assert_eq!(sim.packet().teams[0].players[7].penalty, Penalty::SUBSTITUTE);
    }

    #[test]
    fn manual_commands_drive_the_game() {
        let mut sim = manual();
        sim.advance(0.0);
        sim.advance(100.0);
        // Without auto, the operator's steps wait.
        assert_eq!(sim.state(), State::INITIAL);
        sim.command(&SimCommand::SetState(State::READY)).unwrap();
        // READY's countdown is the GameController's own.
        sim.advance(145.0);
        assert_eq!(sim.state(), State::SET);
        sim.advance(500.0);
        assert_eq!(sim.state(), State::SET);
        assert_eq!(sim.packet().secs_remaining, 600);
        assert_eq!(
            sim.command(&SimCommand::Goal { team: 0 }),
            Err(SimError::NotPlaying { what: "a goal", state: State::SET })
        );
        sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
        sim.advance(510.0);
        assert_eq!(sim.packet().secs_remaining, 590);
        sim.command(&SimCommand::Penalise { team: 0, player: 5, penalty: Penalty::REQUEST_FOR_PICKUP }).unwrap();
        assert_eq!(sim.packet().teams[0].players[4].penalty, Penalty::REQUEST_FOR_PICKUP);
        sim.command(&SimCommand::Unpenalise { team: 0, player: 5 }).unwrap();
        assert_eq!(sim.packet().teams[0].players[4].penalty, Penalty::NONE);
        sim.command(&SimCommand::SetPlay { team: 1, set_play: SetPlay::CORNER_KICK }).unwrap();
        let p = sim.packet();
        assert_eq!((p.set_play, p.kicking_team, p.secondary_time), (SetPlay::CORNER_KICK, Some(2), 30));
        sim.command(&SimCommand::SetPlay { team: 1, set_play: SetPlay::NONE }).unwrap();
        assert_eq!(sim.packet().set_play, SetPlay::NONE);
        sim.command(&SimCommand::SetState(State::FINISHED)).unwrap();
        // Half-time waits for the operator too; INITIAL starts the second half.
        sim.advance(2000.0);
        assert!(sim.packet().first_half);
        sim.command(&SimCommand::SetState(State::INITIAL)).unwrap();
        assert!(!sim.packet().first_half);
        sim.command(&SimCommand::SetState(State::FINISHED)).unwrap();
        assert!(sim.game_over());
        assert_eq!(sim.command(&SimCommand::SetState(State::READY)), Err(SimError::GameOver));
        sim.command(&SimCommand::SetAuto(true)).unwrap();
        assert!(sim.auto());
    }

    #[test]
    fn bad_commands_are_refused() {
        let mut sim = manual();
        assert_eq!(sim.command(&SimCommand::Goal { team: 2 }), Err(SimError::NoSuchTeam(2)));
        assert_eq!(
            sim.command(&SimCommand::Penalise { team: 0, player: 0, penalty: Penalty::MANUAL }),
            Err(SimError::NoSuchPlayer { player: 0, players: 7 })
        );
        assert_eq!(
            sim.command(&SimCommand::Unpenalise { team: 1, player: 8 }),
            Err(SimError::NoSuchPlayer { player: 8, players: 7 })
        );
        assert_eq!(
            sim.command(&SimCommand::Penalise { team: 0, player: 1, penalty: Penalty::NONE }),
            Err(SimError::NotAPenalty(Penalty::NONE))
        );
        assert_eq!(sim.packet(), manual().packet());
    }

    #[test]
    fn bad_parameters_name_the_value() {
        let mut p = game();
        p.teams[1].number = p.teams[0].number;
        assert!(matches!(GameControllerSimulator::new(&p), Err(SimError::Params(m)) if m.contains("team numbers")));
        let mut p = game();
        p.script[0].command = SimCommand::Penalise { team: 0, player: 9, penalty: Penalty::MANUAL };
        let e = GameControllerSimulator::new(&p).unwrap_err().to_string();
        assert!(e.contains("script event 0") && e.contains("player 9"), "{e}");
        let mut p = game();
        p.ready_duration = f64::NAN;
        assert!(GameControllerSimulator::new(&p).unwrap_err().to_string().contains("ready_duration"));
        let mut p = game();
        p.script[1].at = 600.0;
        assert!(GameControllerSimulator::new(&p).is_err());
    }

    /// The half GameController3 played for the real packets DESIGN.md
    /// points to (team 5 against 12, home kicks off), driven by hand: the
    /// simulator's packets carry the same header, clocks and penalties.
    /// One deliberate difference: during a set play the simulator names the
    /// kicking team, where those packets say none.
    #[test]
    fn a_hand_driven_half_matches_gamecontroller3() {
        let mut p = GameSimParams { auto: false, script: Vec::new(), ..game() };
        p.teams = [
            SimTeamParams {
                number: 5,
                field_player_colour: Colour::BLUE,
                goalkeeper_colour: Colour::YELLOW,
                goalkeeper: 1,
            },
            SimTeamParams {
                number: 12,
                field_player_colour: Colour::RED,
                goalkeeper_colour: Colour::BLACK,
                goalkeeper: 1,
            },
        ];
        let mut sim = GameControllerSimulator::new(&p).unwrap();
        // packetNumber, state, setPlay, kickingTeam, secsRemaining, secondaryTime, and away robot 3.
        type Row = (u8, u8, u8, u8, i16, i16, (u8, u8));
        let row = |sim: &mut GameControllerSimulator| -> Row {
            let bytes = crate::referee::gamecontroller::encode_control(&sim.next_packet());
            let i16_at = |at: usize| i16::from_le_bytes([bytes[at], bytes[at + 1]]);
            (bytes[5], bytes[10], bytes[11], bytes[13], i16_at(14), i16_at(16), (bytes[82], bytes[83]))
        };
        let mut rows = Vec::new();
        sim.advance(0.0);
        rows.push(row(&mut sim));
        sim.command(&SimCommand::SetState(State::READY)).unwrap();
        rows.push(row(&mut sim));
        sim.advance(45.0);
        rows.push(row(&mut sim));
        sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
        rows.push(row(&mut sim));
        sim.advance(65.0);
        sim.command(&SimCommand::Penalise { team: 1, player: 3, penalty: Penalty::PLAYER_PUSHING }).unwrap();
        rows.push(row(&mut sim));
        sim.advance(75.0);
        sim.command(&SimCommand::SetPlay { team: 0, set_play: SetPlay::CORNER_KICK }).unwrap();
        rows.push(row(&mut sim));
        sim.advance(80.0);
        sim.command(&SimCommand::Goal { team: 0 }).unwrap();
        rows.push(row(&mut sim));
        assert_eq!(
            rows,
            vec![
                (0, 0, 0, 5, 600, 0, (0, 0)),
                (1, 1, 0, 5, 600, 45, (0, 0)),
                (2, 2, 0, 5, 600, 0, (0, 0)),
                (3, 3, 0, 5, 600, 10, (0, 0)),
                (4, 3, 0, 255, 580, 0, (2, 45)),
                (5, 3, 3, 5, 570, 30, (2, 35)),
                (6, 1, 0, 12, 565, 45, (2, 30)),
            ]
        );
        let last = sim.packet();
        assert_eq!((last.teams[0].score, last.teams[0].players[7].penalty), (1, Penalty::SUBSTITUTE));
    }

    #[test]
    fn packet_numbers_advance_per_packet_and_wrap() {
        let mut sim = manual();
        assert_eq!(sim.packet().packet_number, 0);
        let numbers: Vec<u8> = (0..300).map(|_| sim.next_packet().packet_number).collect();
        assert_eq!(numbers[0], 0);
        assert_eq!(numbers[255], 255);
        assert_eq!(numbers[256], 0);
        assert_eq!(sim.packet().packet_number, 44);
        // Time going backwards or NaN changes nothing.
        sim.advance(10.0);
        let before = sim.packet();
        sim.advance(5.0);
        sim.advance(f64::NAN);
        assert_eq!(sim.packet(), before);
    }
}
