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

    /// One line for the status bar: heard of the budget and what is left
    /// (while a GameController keeps the budget), the largest against the limit.
    pub fn text(&self, team: TeamColour) -> String {
        let t = self.team(team);
        let budget = match t.budget_left {
            Some(left) => format!(" / {} · {left} left", self.budget),
            None => " · no GameController".to_string(),
        };
        let over =
            if t.oversize > 0 { format!(" · {} over {} B", t.oversize, self.limit_bytes) } else { String::new() };
        format!("Team messages {}{budget} · largest {} of {} B{over}", t.heard, t.largest_bytes, self.limit_bytes)
    }

    /// Whether the team is in trouble: a message over the limit, or the
    /// GameController's budget spent.
    pub fn alarming(&self, team: TeamColour) -> bool {
        let t = self.team(team);
        t.oversize > 0 || t.budget_left == Some(0)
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
        assert_eq!(m.text(TeamColour::Cyan), "Team messages 2 · no GameController · largest 120 of 128 B");
        m.set_budget_left(TeamColour::Cyan, 1198);
        assert_eq!(m.text(TeamColour::Cyan), "Team messages 2 / 1200 · 1198 left · largest 120 of 128 B");
        assert_eq!(
            m.text(TeamColour::Magenta),
            "Team messages 1 · no GameController · largest 130 of 128 B · 1 over 128 B"
        );
    }

    #[test]
    fn a_spent_budget_alarms_once_a_gamecontroller_keeps_it() {
        let mut m = TeamMessageMeter::new(128, 2);
        m.hear(TeamColour::Cyan, 50);
        m.hear(TeamColour::Cyan, 50);
        m.hear(TeamColour::Cyan, 50);
        // In the lab, with no GameController, the budget is not in force.
        assert!(!m.alarming(TeamColour::Cyan));
        m.set_budget_left(TeamColour::Cyan, 1);
        assert!(!m.alarming(TeamColour::Cyan));
        m.set_budget_left(TeamColour::Cyan, 0);
        assert!(m.alarming(TeamColour::Cyan));
    }
}
