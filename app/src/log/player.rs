//! The log player's clock (thesis §6.1.1): where in the log the operator
//! is, whether it plays and how fast, the steps, and the in and out marks of
//! a clip (the thesis' video editor), whose preview plays it in a loop.

use crate::log::replay::PlayerParams;

const NS_PER_S: f64 = 1e9;

/// How far a step moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    Frame,
    Short,
    Long,
}

#[derive(Clone, Debug)]
pub struct PlayClock {
    params: PlayerParams,
    start_ns: u64,
    end_ns: u64,
    cursor_ns: u64,
    pub playing: bool,
    /// Index into the parameters' speeds.
    speed: usize,
    in_ns: Option<u64>,
    out_ns: Option<u64>,
    /// Playing loops between the in and out marks.
    pub preview: bool,
}

impl PlayClock {
    /// Paused at the start of a log spanning `start_ns..=end_ns`, at real time.
    pub fn new(params: PlayerParams, start_ns: u64, end_ns: u64) -> Self {
        let speed = params.speeds.iter().position(|&s| s == 1.0).unwrap_or(0);
        PlayClock {
            params,
            start_ns,
            end_ns: end_ns.max(start_ns),
            cursor_ns: start_ns,
            playing: false,
            speed,
            in_ns: None,
            out_ns: None,
            preview: false,
        }
    }

    pub fn cursor_ns(&self) -> u64 {
        self.cursor_ns
    }

    pub fn start_ns(&self) -> u64 {
        self.start_ns
    }

    pub fn end_ns(&self) -> u64 {
        self.end_ns
    }

    /// Seconds from the log's start to the cursor.
    pub fn elapsed_s(&self) -> f64 {
        (self.cursor_ns - self.start_ns) as f64 / NS_PER_S
    }

    pub fn duration_s(&self) -> f64 {
        (self.end_ns - self.start_ns) as f64 / NS_PER_S
    }

    pub fn speed(&self) -> f64 {
        self.params.speeds[self.speed]
    }

    pub fn speeds(&self) -> &[f64] {
        &self.params.speeds
    }

    pub fn set_speed_index(&mut self, index: usize) {
        self.speed = index.min(self.params.speeds.len() - 1);
    }

    pub fn speed_index(&self) -> usize {
        self.speed
    }

    pub fn faster(&mut self) {
        self.set_speed_index(self.speed + 1);
    }

    pub fn slower(&mut self) {
        self.speed = self.speed.saturating_sub(1);
    }

    /// Moves the cursor, kept inside the log.
    pub fn seek(&mut self, time_ns: u64) {
        self.cursor_ns = time_ns.clamp(self.start_ns, self.end_ns);
    }

    /// A step forwards (`forward`) or back; stepping pauses, as in any player.
    pub fn step(&mut self, step: Step, forward: bool) {
        let s = match step {
            Step::Frame => self.params.frame_s,
            Step::Short => self.params.short_step_s,
            Step::Long => self.params.long_step_s,
        };
        let delta = (s * NS_PER_S).round() as u64;
        self.playing = false;
        let to = if forward { self.cursor_ns.saturating_add(delta) } else { self.cursor_ns.saturating_sub(delta) };
        self.seek(to);
    }

    pub fn toggle_play(&mut self) {
        if !self.playing && self.cursor_ns >= self.end_ns {
            // Playing again from the end starts over.
            self.cursor_ns = self.start_ns;
        }
        self.playing = !self.playing;
    }

    /// Lets `wall_s` seconds of the operator's time pass: the cursor moves
    /// by that times the speed, stops at the end, or loops in a preview.
    pub fn advance(&mut self, wall_s: f64) {
        if !(self.playing && wall_s.is_finite() && wall_s > 0.0) {
            return;
        }
        let to = self.cursor_ns.saturating_add((wall_s * self.speed() * NS_PER_S) as u64);
        match (self.preview, self.clip()) {
            (true, Some((from, until))) => {
                self.cursor_ns = if to >= until || to < from { from } else { to };
            }
            _ => {
                self.seek(to);
                if self.cursor_ns >= self.end_ns {
                    self.playing = false;
                }
            }
        }
    }

    pub fn mark_in(&mut self) {
        self.in_ns = Some(self.cursor_ns);
    }

    pub fn mark_out(&mut self) {
        self.out_ns = Some(self.cursor_ns);
    }

    pub fn clear_marks(&mut self) {
        (self.in_ns, self.out_ns, self.preview) = (None, None, false);
    }

    pub fn in_ns(&self) -> Option<u64> {
        self.in_ns
    }

    pub fn out_ns(&self) -> Option<u64> {
        self.out_ns
    }

    /// The marked clip, in before out; `None` until both marks are set apart.
    pub fn clip(&self) -> Option<(u64, u64)> {
        match (self.in_ns, self.out_ns) {
            (Some(a), Some(b)) if a != b => Some((a.min(b), a.max(b))),
            _ => None,
        }
    }

    /// Plays the clip from its in mark, in a loop.
    pub fn start_preview(&mut self) {
        if let Some((from, _)) = self.clip() {
            self.cursor_ns = from;
            self.preview = true;
            self.playing = true;
        }
    }
}

/// "1:05.3": minutes, seconds and tenths, how the player shows a time.
pub fn clock_text(seconds: f64) -> String {
    let tenths = (seconds.max(0.0) * 10.0).round() as u64;
    format!("{}:{:02}.{}", tenths / 600, tenths / 10 % 60, tenths % 10)
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    fn clock() -> PlayClock {
        PlayClock::new(PlayerParams::builtin(), 100 * S, 160 * S)
    }

    #[test]
    fn it_opens_paused_at_the_start_at_real_time() {
        let c = clock();
        assert_eq!((c.cursor_ns(), c.playing, c.speed()), (100 * S, false, 1.0));
        assert!((c.duration_s() - 60.0).abs() < 1e-12);
    }

    #[test]
    fn steps_move_by_a_frame_a_second_or_ten_and_pause() {
        let mut c = clock();
        c.playing = true;
        c.step(Step::Frame, true);
        assert_eq!(c.cursor_ns(), 100 * S + S / 10);
        assert!(!c.playing);
        c.step(Step::Long, true);
        c.step(Step::Short, false);
        assert_eq!(c.cursor_ns(), 109 * S + S / 10);
        // Never before the start or after the end.
        for _ in 0..20 {
            c.step(Step::Long, false);
        }
        assert_eq!(c.cursor_ns(), 100 * S);
        c.seek(u64::MAX);
        assert_eq!(c.cursor_ns(), 160 * S);
    }

    #[test]
    fn playing_moves_at_the_speed_and_stops_at_the_end() {
        let mut c = clock();
        c.toggle_play();
        c.faster();
        assert_eq!(c.speed(), 2.0);
        c.advance(1.5);
        assert_eq!(c.cursor_ns(), 103 * S);
        c.advance(100.0);
        assert_eq!((c.cursor_ns(), c.playing), (160 * S, false));
        // Play at the end starts over.
        c.toggle_play();
        assert_eq!((c.cursor_ns(), c.playing), (100 * S, true));
        for _ in 0..20 {
            c.slower();
        }
        assert_eq!(c.speed(), PlayerParams::builtin().speeds[0]);
    }

    #[test]
    fn a_preview_loops_inside_the_clip_whichever_mark_came_first() {
        let mut c = clock();
        c.seek(130 * S);
        c.mark_in();
        c.seek(120 * S);
        c.mark_out();
        assert_eq!(c.clip(), Some((120 * S, 130 * S)));
        c.start_preview();
        assert_eq!((c.cursor_ns(), c.playing), (120 * S, true));
        c.advance(9.0);
        assert_eq!(c.cursor_ns(), 129 * S);
        c.advance(2.0);
        assert_eq!(c.cursor_ns(), 120 * S);
        c.clear_marks();
        assert_eq!(c.clip(), None);
        assert!(!c.preview);
    }

    #[test]
    fn one_mark_or_two_equal_marks_are_no_clip() {
        let mut c = clock();
        c.mark_in();
        assert_eq!(c.clip(), None);
        c.mark_out();
        assert_eq!(c.clip(), None);
        c.start_preview();
        assert!(!c.preview && !c.playing);
    }

    #[test]
    fn times_read_as_minutes_seconds_and_tenths() {
        assert_eq!(clock_text(0.0), "0:00.0");
        assert_eq!(clock_text(65.34), "1:05.3");
        assert_eq!(clock_text(3599.96), "60:00.0");
    }
}
