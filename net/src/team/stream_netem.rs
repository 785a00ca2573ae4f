//! `--netem` on a TCP link (the simulator's RefBox connection). TCP turns
//! the field network's faults into waits: the kernel retransmits a lost
//! segment after its retransmission timeout (doubling on each retry), and
//! delivers in order, once. So here a message is held for `delay` ±
//! `jitter`, plus one timeout per lost try; it never overtakes an earlier
//! one, and `reorder` and `duplicate` change nothing. A message lost more
//! often than the retries allow is dropped, as a connection that gives up
//! would lose it.

use crate::team::netem::{NetemParams, uniform};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// How TCP retries a lost segment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RetransmitParams {
    /// The first retransmission timeout, s (Linux's minimum is 0.2 s).
    pub timeout_s: f64,
    /// Retries before the message is given up.
    pub max_retries: u32,
}

/// What a [`StreamNetem`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct StreamNetemStats {
    pub offered: u64,
    pub delivered: u64,
    /// Tries lost and retransmitted.
    pub retransmits: u64,
    /// Messages given up after `max_retries`.
    pub given_up: u64,
}

/// Messages of one direction of a TCP link, held back by the faults.
pub struct StreamNetem<T> {
    params: NetemParams,
    retransmit: RetransmitParams,
    state: u64,
    held: VecDeque<(Instant, T)>,
    stats: StreamNetemStats,
}

impl<T> StreamNetem<T> {
    pub fn new(params: NetemParams, retransmit: RetransmitParams, seed: u64) -> Self {
        Self {
            params,
            retransmit,
            state: seed ^ 0x5851_f42d_4c95_7f2d,
            held: VecDeque::new(),
            stats: Default::default(),
        }
    }

    pub fn stats(&self) -> StreamNetemStats {
        self.stats
    }

    /// Takes `item`, sent at `now`.
    pub fn offer(&mut self, now: Instant, item: T) {
        self.stats.offered += 1;
        let mut wait_s = (self.params.delay_ms + self.params.jitter_ms * (2.0 * uniform(&mut self.state) - 1.0)) / 1e3;
        let mut timeout_s = self.retransmit.timeout_s;
        let mut retries = 0;
        while uniform(&mut self.state) < self.params.loss {
            if retries == self.retransmit.max_retries {
                self.stats.given_up += 1;
                return;
            }
            retries += 1;
            self.stats.retransmits += 1;
            wait_s += timeout_s;
            timeout_s *= 2.0;
        }
        let due = now + Duration::from_secs_f64(wait_s.max(0.0));
        // In order: nothing leaves before what was sent ahead of it.
        let due = self.held.back().map_or(due, |&(last, _)| due.max(last));
        self.held.push_back((due, item));
    }

    /// What is due by `now`, in the order it was sent.
    pub fn due(&mut self, now: Instant) -> Vec<T> {
        let mut out = Vec::new();
        while self.held.front().is_some_and(|&(due, _)| due <= now) {
            out.extend(self.held.pop_front().map(|(_, item)| item));
        }
        self.stats.delivered += out.len() as u64;
        out
    }

    pub fn held(&self) -> usize {
        self.held.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RETRANSMIT: RetransmitParams = RetransmitParams { timeout_s: 0.2, max_retries: 15 };

    fn faults(spec: &str) -> NetemParams {
        spec.parse().unwrap()
    }

    #[test]
    fn messages_come_out_in_order_once_and_no_earlier_than_the_delay() {
        let mut link = StreamNetem::new(faults("loss=30%,delay=50,jitter=20,reorder=50%,duplicate=50%"), RETRANSMIT, 1);
        let t0 = Instant::now();
        for i in 0..1000u32 {
            link.offer(t0 + Duration::from_millis(u64::from(i)), i);
        }
        let mut got = Vec::new();
        // Until all is out: one message's retries hold back all behind it.
        let mut ms = 0;
        while ms < 1000 || link.held() > 0 {
            ms += 10;
            let now = t0 + Duration::from_millis(ms);
            let out = link.due(now);
            for &i in &out {
                // Sent at i ms, it waited at least delay - jitter.
                assert!(ms >= u64::from(i) + 30, "{i} out at {ms} ms");
            }
            got.extend(out);
        }
        let s = link.stats();
        let kept: Vec<u32> = (0..1000).collect();
        assert_eq!(s.given_up, 0, "{s:?}");
        assert_eq!(got, kept, "in order, each once");
        assert!(s.retransmits > 300 && s.retransmits < 600, "about 0.3/0.7 per message: {s:?}");
        assert_eq!(link.held(), 0);
    }

    #[test]
    fn a_lost_try_waits_for_the_retransmission() {
        let mut link = StreamNetem::new(faults("loss=50%"), RETRANSMIT, 7);
        let t0 = Instant::now();
        let mut waits = Vec::new();
        for i in 0..200 {
            link.offer(t0, i);
            let mut ms = 0;
            while link.held() > 0 {
                ms += 1;
                link.due(t0 + Duration::from_millis(ms));
            }
            waits.push(ms);
        }
        // Each message waits 0, 200, 600, 1400 ms... (doubling timeouts):
        // read at the first millisecond, or after 200 × (2^k − 1) ms.
        for &w in &waits {
            assert!(w == 1 || ((w + 200) % 200 == 0 && ((w + 200) / 200).is_power_of_two()), "{w} ms");
        }
        assert!(waits.iter().filter(|&&w| w == 1).count() > 60, "half need no retry: {waits:?}");
    }

    #[test]
    fn a_message_lost_every_try_is_given_up() {
        let mut link = StreamNetem::new(faults("loss=100%"), RETRANSMIT, 3);
        link.offer(Instant::now(), ());
        assert_eq!(link.stats().given_up, 1);
        assert_eq!(link.stats().retransmits, u64::from(RETRANSMIT.max_retries));
        assert_eq!(link.held(), 0);
    }
}
