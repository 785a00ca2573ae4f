//! SPL team-message rationing (DESIGN.md "SPL GameController": at most 128
//! bytes a message and about 1200 messages per team per game, or the team
//! loses its goals; the thesis' robots share at up to 10 Hz, §3.2.1.3, which
//! an SPL game cannot afford).
//!
//! The GameController tells every robot how many messages its team may still
//! send. Each robot spends the team's remainder evenly over the game time
//! left, shared with its team mates, keeping a reserve for the end, and never
//! faster than the league's normal share period.

use crate::config::{ConfigError, invalid, parse_toml};
use serde::{Deserialize, Serialize};

/// How a robot rations its team's messages, from `assets/agent/message_budget.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MessageBudgetParams {
    /// Largest team message the league allows, bytes: the league profile's
    /// (`team_messages.max_bytes`, see [`Self::for_league`]), not this file's.
    #[serde(skip, default = "no_size_limit")]
    pub max_bytes: usize,
    /// Messages the team keeps back for added time and miscounts.
    pub reserve: u16,
    /// Shortest time between two of one robot's messages, s.
    pub min_period_s: f64,
    /// Longest: a robot silent for longer looks lost to its team mates, s.
    pub max_period_s: f64,
    /// Playing time of one half, s: what is left after the first half.
    pub half_duration_s: f64,
}

fn no_size_limit() -> usize {
    usize::MAX
}

pub const BUILTIN_MESSAGE_BUDGET: &str = include_str!("../../../assets/agent/message_budget.toml");

impl MessageBudgetParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_MESSAGE_BUDGET, "assets/agent/message_budget.toml")
            .expect("the built-in message budget is valid")
    }

    /// The built-in rationing under `league`'s message size limit.
    pub fn for_league(league: &crate::league::LeagueProfile) -> Self {
        Self { max_bytes: league.team_messages.max_bytes.unwrap_or_else(no_size_limit), ..Self::builtin() }
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.min_period_s.is_finite() && self.min_period_s > 0.0) {
            return Err("min_period_s must be positive".into());
        }
        if !(self.max_period_s.is_finite() && self.max_period_s >= self.min_period_s) {
            return Err("max_period_s must be at least min_period_s".into());
        }
        if !(self.half_duration_s.is_finite() && self.half_duration_s > 0.0) {
            return Err("half_duration_s must be positive".into());
        }
        Ok(())
    }
}

/// What the GameController says about the team's budget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BudgetState {
    /// Messages the team may still send.
    pub remaining: u16,
    /// Seconds left in the half (negative in added time).
    pub secs_remaining: f64,
    pub first_half: bool,
}

impl BudgetState {
    /// Playing time left in the game, s: this half's and, in the first, the second's.
    pub fn game_secs_left(&self, params: &MessageBudgetParams) -> f64 {
        let second = if self.first_half { params.half_duration_s } else { 0.0 };
        self.secs_remaining.max(0.0) + second
    }
}

/// One robot's share of its team's budget.
#[derive(Clone, Debug)]
pub struct MessageRation {
    params: MessageBudgetParams,
    last_sent: Option<f64>,
    sent: u64,
    withheld: u64,
}

impl MessageRation {
    pub fn new(params: MessageBudgetParams) -> Self {
        Self { params, last_sent: None, sent: 0, withheld: 0 }
    }

    pub fn params(&self) -> &MessageBudgetParams {
        &self.params
    }

    /// Time between this robot's messages that spends what the team has
    /// left evenly over the game, s; `None` once only the reserve is left.
    pub fn period(&self, budget: &BudgetState, team_size: usize) -> Option<f64> {
        let spendable = budget.remaining.saturating_sub(self.params.reserve);
        if spendable == 0 {
            return None;
        }
        let per_robot = f64::from(spendable) / team_size.max(1) as f64;
        let even = budget.game_secs_left(&self.params) / per_robot;
        Some(even.clamp(self.params.min_period_s, self.params.max_period_s))
    }

    /// Whether a message may go at agent time `now`; counts it as sent if so.
    /// Without a GameController (`budget` None, a lab) only the shortest
    /// period holds.
    pub fn take(&mut self, now: f64, budget: Option<&BudgetState>, team_size: usize) -> bool {
        let period = match budget {
            Some(b) => self.period(b, team_size),
            None => Some(self.params.min_period_s),
        };
        let due = match (period, self.last_sent) {
            (None, _) => false,
            (Some(_), None) => true,
            (Some(p), Some(last)) => now - last >= p,
        };
        if due {
            self.last_sent = Some(now);
            self.sent += 1;
        } else {
            self.withheld += 1;
        }
        due
    }

    pub fn sent(&self) -> u64 {
        self.sent
    }

    /// Messages the agent had to share but the budget held back.
    pub fn withheld(&self) -> u64 {
        self.withheld
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> MessageBudgetParams {
        MessageBudgetParams::builtin()
    }

    fn playing(remaining: u16, secs_remaining: f64, first_half: bool) -> BudgetState {
        BudgetState { remaining, secs_remaining, first_half }
    }

    /// Runs one robot of a team of `team` for `seconds` of agent time at
    /// 100 Hz, the team spending in step; the messages this robot sent.
    fn spend(team: usize, seconds: f64, budget: u16) -> (u64, u16) {
        let p = params();
        let mut ration = MessageRation::new(p.clone());
        let mut remaining = budget;
        let total = 2.0 * p.half_duration_s;
        let steps = (seconds * 100.0) as u64;
        for k in 0..steps {
            let t = k as f64 / 100.0;
            let first = t < p.half_duration_s;
            let secs = if first { p.half_duration_s - t } else { total - t };
            if ration.take(t, Some(&playing(remaining, secs, first)), team) {
                // The team mates send as often: the budget goes `team` at a time.
                remaining = remaining.saturating_sub(team as u16);
            }
        }
        (ration.sent(), remaining)
    }

    #[test]
    fn a_team_of_five_lasts_the_whole_game_and_keeps_its_reserve() {
        let p = params();
        let (sent, left) = spend(5, 2.0 * p.half_duration_s, 1200);
        assert!(left >= p.reserve, "left {left}");
        // It spends what it may: all but the reserve, to within a round of messages.
        assert!(left <= p.reserve + 5 * 2, "left {left}");
        assert!(sent > 200, "sent {sent}");
    }

    #[test]
    fn the_period_stays_within_its_bounds() {
        let p = params();
        let r = MessageRation::new(p.clone());
        let plenty = r.period(&playing(u16::MAX, 10.0, false), 5).unwrap();
        assert_eq!(plenty, p.min_period_s);
        let scarce = r.period(&playing(p.reserve + 1, 600.0, true), 5).unwrap();
        assert_eq!(scarce, p.max_period_s);
        assert_eq!(r.period(&playing(p.reserve, 600.0, true), 5), None);
    }

    #[test]
    fn nothing_goes_once_only_the_reserve_is_left() {
        let p = params();
        let mut r = MessageRation::new(p.clone());
        assert!(!r.take(0.0, Some(&playing(p.reserve, 300.0, true)), 5));
        assert_eq!(r.sent(), 0);
        assert_eq!(r.withheld(), 1);
    }

    #[test]
    fn without_a_gamecontroller_only_the_shortest_period_holds() {
        let p = params();
        let mut r = MessageRation::new(p.clone());
        assert!(r.take(0.0, None, 5));
        assert!(!r.take(p.min_period_s / 2.0, None, 5));
        assert!(r.take(p.min_period_s, None, 5));
    }

    #[test]
    fn added_time_counts_as_nothing_left() {
        let p = params();
        assert_eq!(playing(100, -20.0, false).game_secs_left(&p), 0.0);
        assert_eq!(playing(100, 30.0, true).game_secs_left(&p), 30.0 + p.half_duration_s);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let text = BUILTIN_MESSAGE_BUDGET.replace("min_period_s = 0.1", "min_period_s = 0.0");
        assert!(MessageBudgetParams::from_toml(&text, "b.toml").is_err());
    }
}
