//! The referee simulator: a GameController state machine that walks a
//! whole game (DESIGN.md "SPL GameController", "Humanoid Soccer League";
//! thesis §3.1.2: the referees' GameController sends their calls straight to
//! the robots, whose GCWatcher process listens, §5.1). It stands in for
//! GameController3 (SPL, v18) and the HSL GameController (v19, v20).
//!
//! INITIAL → STANDBY (SPL only) → READY → SET → PLAYING, with penalties
//! issued and lifted, goals (back to READY, the other team kicks off), the
//! set plays, the half's end (FINISHED, half-time) and the second half, then
//! FINISHED for good. The HSL adds the `stopped` flag (a brief stop, and each
//! set play's placement, during which the set play's and the penalties'
//! clocks wait), cautions (a second one sends the robot off), warnings (v19),
//! sending off, and a penalty shoot-out when the game ends level. Time is an input ([`GameControllerSimulator::advance`]); the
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
    /// HSL: play stays stopped this long for a set play's placement, and
    /// for a brief stop, in auto mode.
    pub stop_duration: f64,
    /// A penalty shoot-out after the second half when the score is level.
    #[serde(default)]
    pub shoot_out: Option<ShootOutParams>,
}

/// The penalty shoot-out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShootOutParams {
    /// Shots each team takes (the HSL's 3).
    pub shots: u8,
    /// Time for one shot, s (the HSL's 60).
    pub shot_duration: f64,
    /// In auto mode, whether each shot of team 0 and of team 1 scores, in
    /// order; a shot not listed misses.
    pub goals: [Vec<bool>; 2],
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
    /// HSL: a caution (yellow card); the second sends the robot off. In v20
    /// the robot also serves a penalty for it.
    Caution {
        team: usize,
        player: u8,
    },
    /// HSL v19: a warning.
    Warn {
        team: usize,
        player: u8,
    },
    /// HSL: off for the rest of the game (a red card).
    SendOff {
        team: usize,
        player: u8,
    },
    /// HSL: stops play (`true`) or lets it go on (`false`).
    Stop(bool),
    /// Starts the penalty shoot-out (after the second half).
    ShootOut,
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
    #[error("{what} does not exist in GameController version {version}")]
    NotInVersion { what: String, version: u8 },
    #[error("no shoot-out: the parameters have none, or the second half has not finished")]
    NoShootOut,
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
    /// HSL: play is stopped; `stop_left_ms` is how long before auto mode lets it go on.
    stopped: bool,
    stop_left_ms: i64,
    cautions: [[u8; MAX_PLAYERS]; 2],
    warnings: [[u8; MAX_PLAYERS]; 2],
    game_phase: GamePhase,
    /// The shoot-out: shots taken by each team, and the bits of those that scored.
    shots_taken: [u8; 2],
    shots_scored: [u16; 2],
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
            ("stop_duration", self.stop_duration, 0.0, 3600.0),
        ];
        for (name, v, lo, hi) in durations {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return bad(format!("{name} {v} s is not in {lo}..={hi}"));
            }
        }
        if self.version.is_hsl() && self.standby_duration > 0.0 {
            return bad(format!(
                "standby_duration {} s: version {} has no STANDBY",
                self.standby_duration, self.version
            ));
        }
        if self.version.is_hsl() && usize::from(self.competition_type) >= 3 {
            return bad(format!("competition_type {} is not SMALL 0, MIDDLE 1 or LARGE 2", self.competition_type));
        }
        if let Some(so) = &self.shoot_out
            && !(so.shots >= 1
                && so.shots <= 16
                && so.shot_duration.is_finite()
                && (0.001..=f64::from(i16::MAX)).contains(&so.shot_duration)
                && so.goals.iter().all(|g| g.len() <= usize::from(so.shots)))
        {
            return bad("shoot_out: 1..=16 shots of a positive duration, and no more goals listed than shots".into());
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
        let version = self.version;
        let exists = |ok: bool, what: String| {
            if ok { Ok(()) } else { Err(SimError::NotInVersion { what, version: version.number() }) }
        };
        match *c {
            SimCommand::SetState(s) => exists(s.exists_in(version), format!("state {s:?}")),
            SimCommand::SetAuto(_) | SimCommand::Half { .. } | SimCommand::ShootOut => Ok(()),
            SimCommand::Goal { team: t } | SimCommand::KickingTeam { team: t } => team(t),
            SimCommand::SetPlay { team: t, set_play } => {
                team(t)?;
                exists(set_play.exists_in(version), format!("set play {set_play:?}"))
            }
            SimCommand::Penalise { team: t, player: p, penalty } => {
                team(t)?;
                player(p)?;
                exists(penalty.exists_in(version), format!("penalty {penalty:?}"))?;
                // Cautions and sending off have their own commands.
                if matches!(penalty, Penalty::NONE | Penalty::SUBSTITUTE | Penalty::SENT_OFF | Penalty::CAUTIONED) {
                    return Err(SimError::NotAPenalty(penalty));
                }
                Ok(())
            }
            SimCommand::Unpenalise { team: t, player: p } | SimCommand::SendOff { team: t, player: p } => {
                team(t).and(player(p))?;
                exists(version.is_hsl() || matches!(c, SimCommand::Unpenalise { .. }), "sending off".into())
            }
            SimCommand::Caution { team: t, player: p } => {
                team(t).and(player(p))?;
                exists(version.is_hsl(), "a caution".into())
            }
            SimCommand::Warn { team: t, player: p } => {
                team(t).and(player(p))?;
                exists(version == GcVersion::V19, "a warning".into())
            }
            SimCommand::Stop(_) => exists(version.is_hsl(), "the stopped flag".into()),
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
            stopped: false,
            stop_left_ms: 0,
            cautions: [[0; MAX_PLAYERS]; 2],
            warnings: [[0; MAX_PLAYERS]; 2],
            game_phase: GamePhase::NORMAL,
            shots_taken: [0; 2],
            shots_scored: [0; 2],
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

    /// Whether play is stopped (HSL).
    pub fn stopped(&self) -> bool {
        self.stopped
    }

    pub fn game_phase(&self) -> GamePhase {
        self.game_phase
    }

    /// Whether the game has ended: the second half, or the shoot-out, has
    /// finished, and no shoot-out is still to come in auto mode.
    pub fn game_over(&self) -> bool {
        self.state == State::FINISHED && !self.first_half && !(self.auto && self.shoot_out_due())
    }

    /// The shoot-out the parameters ask for, once the second half has ended level.
    fn shoot_out_due(&self) -> bool {
        self.params.shoot_out.is_some()
            && self.game_phase == GamePhase::NORMAL
            && !self.first_half
            && self.state == State::FINISHED
            && self.score[0] == self.score[1]
    }

    fn in_shoot_out(&self) -> bool {
        matches!(self.game_phase, GamePhase::PENALTYSHOOT | GamePhase::PENALTY_SHOOT_OUT)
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
        if self.game_over() && !matches!(c, SimCommand::SetAuto(_) | SimCommand::Half { .. } | SimCommand::ShootOut) {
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
            SimCommand::Goal { team } if self.in_shoot_out() => {
                playing("a goal")?;
                self.end_shot(Some(team));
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
                    // Its clock waits while the HSL's referee places the ball.
                    self.secondary_ms = ms(self.params.set_play_duration);
                    if self.params.version.is_hsl() {
                        self.stop(true);
                    }
                }
            }
            SimCommand::Caution { team, player } => {
                let i = usize::from(player - 1);
                self.cautions[team][i] = self.cautions[team][i].saturating_add(1);
                if self.cautions[team][i] >= 2 {
                    // A second caution is a sending off, and the count starts again.
                    self.cautions[team][i] = 0;
                    self.slots[team][i] = Slot { penalty: Penalty::SENT_OFF, left_ms: 0 };
                } else if self.params.version == GcVersion::V20 {
                    self.slots[team][i] =
                        Slot { penalty: Penalty::CAUTIONED, left_ms: ms(self.params.penalty_duration) };
                }
            }
            SimCommand::Warn { team, player } => {
                let i = usize::from(player - 1);
                self.warnings[team][i] = self.warnings[team][i].saturating_add(1);
            }
            SimCommand::SendOff { team, player } => {
                self.slots[team][usize::from(player - 1)] = Slot { penalty: Penalty::SENT_OFF, left_ms: 0 };
            }
            SimCommand::Stop(on) => self.stop(on),
            SimCommand::ShootOut => {
                if self.params.shoot_out.is_none() || self.first_half || self.state != State::FINISHED {
                    return Err(SimError::NoShootOut);
                }
                self.start_shoot_out();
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
        let version = self.params.version;
        let team = |i: usize| {
            let t = &self.params.teams[i];
            let mut players = [RobotInfo::new(Penalty::NONE, 0, version); MAX_PLAYERS];
            for (k, (p, s)) in players.iter_mut().zip(&self.slots[i]).enumerate() {
                let timed = !matches!(s.penalty, Penalty::NONE | Penalty::SUBSTITUTE | Penalty::SENT_OFF);
                let shown = if timed { secs(s.left_ms) } else { 0 };
                *p = RobotInfo::new(s.penalty, u8::try_from(shown).unwrap_or(u8::MAX), version);
                if version.is_hsl() {
                    p.cautions = Some(self.cautions[i][k]);
                }
                if version == GcVersion::V19 {
                    p.warnings = Some(self.warnings[i][k]);
                }
            }
            if self.in_shoot_out() {
                self.shoot_out_lineup(i, &mut players);
            }
            TeamInfo {
                team_number: t.number,
                field_player_colour: t.field_player_colour,
                goalkeeper_colour: t.goalkeeper_colour,
                goalkeeper: t.goalkeeper,
                score: self.score[i],
                penalty_shot: self.shots_taken[i],
                single_shots: self.shots_scored[i],
                message_budget: self.message_budget(i),
                players,
            }
        };
        let clamp = |v: i64| i16::try_from(v).unwrap_or(i16::MAX);
        ControlPacket {
            version,
            packet_number: self.packet_number,
            players_per_team: self.params.players_per_team,
            competition_phase: (!version.is_hsl()).then_some(self.params.competition_phase),
            stopped: version.is_hsl().then_some(self.stopped),
            competition_type: self.params.competition_type,
            game_phase: self.game_phase,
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

    /// In a shoot-out only the shooter and the other team's goalkeeper are
    /// on the field; everybody else is a substitute.
    fn shoot_out_lineup(&self, team: usize, players: &mut [RobotInfo; MAX_PLAYERS]) {
        let shooting = self.kicking == Some(team);
        let keeper = self.params.teams[team].goalkeeper;
        let field_players: Vec<u8> = (1..=self.params.players_per_team).filter(|&p| p != keeper).collect();
        let shooter = field_players
            .get(usize::from(self.shots_taken[team]) % field_players.len().max(1))
            .copied()
            .unwrap_or(keeper);
        let on = if shooting { shooter } else { keeper };
        for (k, p) in players.iter_mut().enumerate() {
            if usize::from(on) != k + 1 && p.penalty != Penalty::SENT_OFF {
                p.penalty = Penalty::SUBSTITUTE;
                p.secs_till_unpenalised = 0;
            }
        }
    }

    /// Whether the half's clock runs now: it goes on through a brief stop,
    /// and stands still in a shoot-out.
    fn clock_runs(&self) -> bool {
        !self.in_shoot_out()
            && (self.state == State::PLAYING || (self.half_started && matches!(self.state, State::READY | State::SET)))
    }

    /// The penalties' clocks, and the set play's, wait while play is stopped.
    fn penalty_clocks_run(&self) -> bool {
        !self.stopped && matches!(self.state, State::STANDBY | State::READY | State::SET | State::PLAYING)
    }

    fn secondary_runs(&self) -> bool {
        !self.stopped
    }

    /// Milliseconds to the nearest clock that will run out, if any runs.
    fn next_boundary_ms(&self) -> Option<i64> {
        let mut next: Option<i64> = None;
        let mut consider = |v: i64| {
            if v > 0 {
                next = Some(next.map_or(v, |n| n.min(v)));
            }
        };
        if self.secondary_runs() {
            consider(self.secondary_ms);
        }
        if self.auto && self.stopped {
            consider(self.stop_left_ms);
        }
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
        if self.in_shoot_out() {
            return None;
        }
        self.params.script.get(self.next_script).filter(|e| e.half == if self.first_half { 1 } else { 2 })
    }

    fn run_clocks(&mut self, step: i64) {
        let down = |v: &mut i64| *v = (*v - step).max(0);
        if self.secondary_runs() {
            down(&mut self.secondary_ms);
        }
        if self.stopped {
            down(&mut self.stop_left_ms);
        }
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
                let timed = !matches!(s.penalty, Penalty::NONE | Penalty::SUBSTITUTE | Penalty::SENT_OFF);
                if s.left_ms == 0 && timed {
                    s.penalty = Penalty::NONE;
                }
            }
        }
        if self.stopped && self.auto && self.stop_left_ms == 0 {
            self.stopped = false;
            return true;
        }
        let waited = self.auto && self.state_left_ms == 0;
        if self.clock_runs() && self.half_left_ms == 0 {
            self.enter(State::FINISHED);
            return true;
        }
        match self.state {
            State::INITIAL if waited => {
                let standby = self.params.standby_duration > 0.0 && !self.params.version.is_hsl();
                self.enter(if standby { State::STANDBY } else { State::READY });
            }
            State::STANDBY if waited => self.enter(State::READY),
            State::READY if self.secondary_ms == 0 => self.enter(State::SET),
            State::SET if waited => self.enter(State::PLAYING),
            // A shot's time is over: it missed.
            State::PLAYING if self.in_shoot_out() && self.secondary_ms == 0 => self.end_shot(None),
            // A kick-off's or set play's time is over: anyone may play the ball.
            State::PLAYING
                if self.secondary_ms == 0
                    && !self.stopped
                    && (self.set_play != SetPlay::NONE || self.kicking.is_some()) =>
            {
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
            State::FINISHED if self.auto && self.shoot_out_due() => self.start_shoot_out(),
            _ => return false,
        }
        true
    }

    /// Stops play, or lets it go on (HSL).
    fn stop(&mut self, on: bool) {
        self.stopped = on;
        self.stop_left_ms = if on { ms(self.params.stop_duration) } else { 0 };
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
                self.secondary_ms = if self.in_shoot_out() {
                    self.params.shoot_out.as_ref().map_or(0, |so| ms(so.shot_duration))
                } else if self.set_play == SetPlay::PENALTY_KICK {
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
                self.stop(false);
                if self.first_half {
                    self.secondary_ms = ms(self.params.half_time_duration);
                }
            }
        }
    }

    /// The shoot-out's first shot: the team that kicked off the first half shoots first.
    fn start_shoot_out(&mut self) {
        self.game_phase =
            if self.params.version.is_hsl() { GamePhase::PENALTY_SHOOT_OUT } else { GamePhase::PENALTYSHOOT };
        self.shots_taken = [0; 2];
        self.shots_scored = [0; 2];
        self.next_shot(self.params.first_kickoff);
    }

    fn next_shot(&mut self, team: usize) {
        self.kicking = Some(team);
        self.set_play = SetPlay::PENALTY_KICK;
        self.enter(State::SET);
    }

    /// Ends the shot under way: `scorer` is the team that scored, if one
    /// did; in auto mode without one, the parameters say.
    fn end_shot(&mut self, scorer: Option<usize>) {
        let Some(team) = self.kicking else { return };
        let shot = self.shots_taken[team];
        let planned = self.auto
            && self.params.shoot_out.as_ref().is_some_and(|so| so.goals[team].get(usize::from(shot)) == Some(&true));
        if scorer == Some(team) || (scorer.is_none() && planned) {
            self.score[team] = self.score[team].saturating_add(1);
            self.shots_scored[team] |= 1u16.checked_shl(u32::from(shot)).unwrap_or(0);
        }
        self.shots_taken[team] = shot.saturating_add(1);
        let shots = self.params.shoot_out.as_ref().map_or(0, |so| so.shots);
        if self.shots_taken.iter().all(|&n| n >= shots) {
            self.enter(State::FINISHED);
        } else {
            self.next_shot(1 - team);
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
        self.game_phase = GamePhase::NORMAL;
        self.stop(false);
        self.enter(State::INITIAL);
    }

    fn start_second_half(&mut self) {
        self.first_half = false;
        self.half_left_ms = ms(self.params.half_duration);
        self.half_elapsed_ms = 0;
        self.half_started = false;
        self.set_play = SetPlay::NONE;
        self.kicking = Some(1 - self.params.first_kickoff);
        self.game_phase = GamePhase::NORMAL;
        self.stop(false);
        // Penalties end with the half; a substitute stays one and a robot sent off stays off.
        for s in self.slots.iter_mut().flatten() {
            if !matches!(s.penalty, Penalty::SUBSTITUTE | Penalty::SENT_OFF) {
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
mod tests;
