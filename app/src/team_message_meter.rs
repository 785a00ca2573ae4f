//! The SPL team-message budget as the station sees it (DESIGN.md "SPL
//! GameController": at most 128 bytes a message, about 1200 a team a game,
//! or the team loses its goals): each team's messages heard, the largest,
//! those over the limit, and what the GameController says is left.

use touchline_agent::worldstate::TeamColour;

/// One team's messages as heard.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TeamMessages {
    pub heard: u64,
    pub largest_bytes: usize,
    /// Messages over the league's limit: each would cost the team its goals.
    pub oversize: u64,
    /// What the GameController says the team may still send, when it runs here.
    pub budget_left: Option<u16>,
}

/// Both teams' messages, against the league's limit and budget.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TeamMessageMeter {
    pub limit_bytes: usize,
    /// The game's budget for each team.
    pub budget: u16,
    /// Cyan first.
    pub teams: [TeamMessages; 2],
}

fn slot(team: TeamColour) -> usize {
    match team {
        TeamColour::Cyan => 0,
        TeamColour::Magenta => 1,
    }
}

impl TeamMessageMeter {
    pub fn new(limit_bytes: usize, budget: u16) -> Self {
        Self { limit_bytes, budget, teams: [TeamMessages::default(); 2] }
    }

    /// Counts one team message of `bytes` from `team`.
    pub fn hear(&mut self, team: TeamColour, bytes: usize) {
        let t = &mut self.teams[slot(team)];
        t.heard += 1;
        t.largest_bytes = t.largest_bytes.max(bytes);
        if bytes > self.limit_bytes {
            t.oversize += 1;
        }
    }

    pub fn set_budget_left(&mut self, team: TeamColour, left: u16) {
        self.teams[slot(team)].budget_left = Some(left);
    }

    pub fn team(&self, team: TeamColour) -> &TeamMessages {
        &self.teams[slot(team)]
    }

    /// One line for the status bar: heard of the budget, what is left, the
    /// largest against the limit.
    pub fn text(&self, team: TeamColour) -> String {
        let t = self.team(team);
        let left = t.budget_left.map_or(String::new(), |l| format!(" · {l} left"));
        let over =
            if t.oversize > 0 { format!(" · {} over {} B", t.oversize, self.limit_bytes) } else { String::new() };
        format!(
            "Team messages {} / {}{left} · largest {} of {} B{over}",
            t.heard, self.budget, t.largest_bytes, self.limit_bytes
        )
    }

    /// Whether the team is in trouble: a message over the limit, or the budget spent.
    pub fn alarming(&self, team: TeamColour) -> bool {
        let t = self.team(team);
        t.oversize > 0 || t.heard >= u64::from(self.budget)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_counted_per_team_with_the_largest_and_the_oversize() {
        let mut m = TeamMessageMeter::new(128, 1200);
        m.hear(TeamColour::Cyan, 100);
        m.hear(TeamColour::Cyan, 120);
        m.hear(TeamColour::Magenta, 130);
        assert_eq!(
            m.team(TeamColour::Cyan),
            &TeamMessages { heard: 2, largest_bytes: 120, oversize: 0, budget_left: None }
        );
        assert_eq!(m.team(TeamColour::Magenta).oversize, 1);
        assert!(!m.alarming(TeamColour::Cyan));
        assert!(m.alarming(TeamColour::Magenta));
        m.set_budget_left(TeamColour::Cyan, 1198);
        assert_eq!(m.text(TeamColour::Cyan), "Team messages 2 / 1200 · 1198 left · largest 120 of 128 B");
        assert_eq!(m.text(TeamColour::Magenta), "Team messages 1 / 1200 · largest 130 of 128 B · 1 over 128 B");
    }

    #[test]
    fn a_spent_budget_alarms() {
        let mut m = TeamMessageMeter::new(128, 2);
        m.hear(TeamColour::Cyan, 50);
        assert!(!m.alarming(TeamColour::Cyan));
        m.hear(TeamColour::Cyan, 50);
        assert!(m.alarming(TeamColour::Cyan));
    }
}
