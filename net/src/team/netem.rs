//! Network fault injection in the process (`--netem loss=P,delay=MS,
//! jitter=MS,reorder=P,duplicate=P`): a competition field's wireless drops,
//! delays, reorders and duplicates datagrams (thesis §3.2.1.3, the team's
//! adaptive TDMA exists because of it). Applied to a socket's sends, it
//! lets the whole system be tested against that on loopback.
//!
//! Like Linux netem: each datagram is lost with probability `loss`, else
//! held for `delay` ± `jitter` (uniform); with probability `reorder` it
//! skips the delay and so overtakes the ones held; with probability
//! `duplicate` a second copy follows with its own delay. The random draws
//! come from a seeded generator, so a run can be repeated.

use serde::Serialize;
use std::collections::BinaryHeap;
use std::net::SocketAddr;
use std::str::FromStr;
use std::time::{Duration, Instant};

/// Uniform in [0, 1) from a SplitMix64 `state`: the faults' seeded draws.
pub(crate) fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The faults to inject; all zero is a perfect network.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct NetemParams {
    /// Probability a datagram is lost, 0–1.
    pub loss: f64,
    /// Mean delay, ms.
    pub delay_ms: f64,
    /// Half-width of the uniform delay spread, ms.
    pub jitter_ms: f64,
    /// Probability a datagram skips the delay, 0–1.
    pub reorder: f64,
    /// Probability a datagram is sent twice, 0–1.
    pub duplicate: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NetemError {
    #[error("--netem {0:?}: each item is NAME=VALUE (loss, delay, jitter, reorder, duplicate)")]
    Item(String),
    #[error("--netem {name}={value}: {why}")]
    Value { name: String, value: String, why: &'static str },
}

impl FromStr for NetemParams {
    type Err = NetemError;

    /// `loss=0.3,delay=50,jitter=20,reorder=0.1,duplicate=0.05`; probabilities
    /// also as percentages (`loss=30%`).
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let mut p = NetemParams::default();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, value) = item.split_once('=').ok_or_else(|| NetemError::Item(item.to_string()))?;
            let bad = |why| NetemError::Value { name: name.to_string(), value: value.to_string(), why };
            let (number, percent) = match value.strip_suffix('%') {
                Some(v) => (v, true),
                None => (value, false),
            };
            let v: f64 = number.trim().parse().map_err(|_| bad("not a number"))?;
            if !v.is_finite() || v < 0.0 {
                return Err(bad("must be a finite number, not negative"));
            }
            let probability = || {
                let q = if percent { v / 100.0 } else { v };
                if q > 1.0 { Err(bad("a probability is at most 1 (100%)")) } else { Ok(q) }
            };
            match name.trim() {
                "loss" => p.loss = probability()?,
                "reorder" => p.reorder = probability()?,
                "duplicate" => p.duplicate = probability()?,
                "delay" if !percent => p.delay_ms = v,
                "jitter" if !percent => p.jitter_ms = v,
                "delay" | "jitter" => return Err(bad("is in milliseconds")),
                _ => return Err(NetemError::Item(item.to_string())),
            }
        }
        if p.jitter_ms > p.delay_ms {
            return Err(NetemError::Value {
                name: "jitter".into(),
                value: p.jitter_ms.to_string(),
                why: "cannot exceed the delay (a datagram cannot leave before it is sent)",
            });
        }
        Ok(p)
    }
}

/// What the injector did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct NetemStats {
    pub offered: u64,
    pub lost: u64,
    pub duplicated: u64,
    pub reordered: u64,
    pub delivered: u64,
}

#[derive(Debug, PartialEq, Eq)]
struct Held {
    due: Instant,
    order: u64,
    to: SocketAddr,
    bytes: Vec<u8>,
}

impl Ord for Held {
    /// Earliest due first (BinaryHeap is a max-heap), then first offered.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.due.cmp(&self.due).then_with(|| other.order.cmp(&self.order))
    }
}

impl PartialOrd for Held {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// Datagrams on their way through a faulty network.
#[derive(Debug)]
pub struct Netem {
    params: NetemParams,
    state: u64,
    held: BinaryHeap<Held>,
    order: u64,
    stats: NetemStats,
}

impl Netem {
    pub fn new(params: NetemParams, seed: u64) -> Self {
        Self {
            params,
            state: seed ^ 0x9e37_79b9_7f4a_7c15,
            held: BinaryHeap::new(),
            order: 0,
            stats: NetemStats::default(),
        }
    }

    pub fn params(&self) -> NetemParams {
        self.params
    }

    pub fn stats(&self) -> NetemStats {
        self.stats
    }

    fn uniform(&mut self) -> f64 {
        uniform(&mut self.state)
    }

    fn hold(&mut self, now: Instant, to: SocketAddr, bytes: Vec<u8>) {
        let reorder = self.uniform() < self.params.reorder;
        let delay_ms = if reorder {
            self.stats.reordered += 1;
            0.0
        } else {
            self.params.delay_ms + self.params.jitter_ms * (2.0 * self.uniform() - 1.0)
        };
        let due = now + Duration::from_secs_f64(delay_ms.max(0.0) / 1000.0);
        self.order += 1;
        self.held.push(Held { due, order: self.order, to, bytes });
    }

    /// Offers one datagram for `to` at `now`.
    pub fn offer(&mut self, now: Instant, to: SocketAddr, bytes: &[u8]) {
        self.stats.offered += 1;
        if self.uniform() < self.params.loss {
            self.stats.lost += 1;
            return;
        }
        if self.uniform() < self.params.duplicate {
            self.stats.duplicated += 1;
            self.hold(now, to, bytes.to_vec());
        }
        self.hold(now, to, bytes.to_vec());
    }

    /// The datagrams due by `now`, in the order they leave.
    pub fn due(&mut self, now: Instant) -> Vec<(SocketAddr, Vec<u8>)> {
        let mut out = Vec::new();
        while self.held.peek().is_some_and(|h| h.due <= now) {
            if let Some(h) = self.held.pop() {
                out.push((h.to, h.bytes));
            }
        }
        self.stats.delivered += out.len() as u64;
        out
    }

    /// When the next held datagram is due.
    pub fn next_due(&self) -> Option<Instant> {
        self.held.peek().map(|h| h.due)
    }

    pub fn held(&self) -> usize {
        self.held.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TO: &str = "127.0.0.1:9";

    #[test]
    fn the_option_reads_every_item_and_refuses_nonsense() {
        let p: NetemParams = "loss=30%,delay=50,jitter=20,reorder=0.1,duplicate=5%".parse().unwrap();
        assert_eq!(p, NetemParams { loss: 0.3, delay_ms: 50.0, jitter_ms: 20.0, reorder: 0.1, duplicate: 0.05 });
        assert_eq!("".parse::<NetemParams>().unwrap(), NetemParams::default());
        for bad in ["loss", "loss=2", "loss=-0.1", "delay=5%", "wobble=1", "loss=x", "delay=10,jitter=20"] {
            assert!(bad.parse::<NetemParams>().is_err(), "{bad}");
        }
    }

    /// Offers `n` numbered datagrams 10 ms apart, then takes everything.
    fn run(params: NetemParams, n: u32) -> (Vec<u32>, NetemStats) {
        let mut net = Netem::new(params, 7);
        let t0 = Instant::now();
        let to: SocketAddr = TO.parse().unwrap();
        let mut got = Vec::new();
        for k in 0..n {
            let now = t0 + Duration::from_millis(u64::from(k) * 10);
            got.extend(net.due(now).into_iter().map(|(_, b)| u32::from_le_bytes(b[..4].try_into().unwrap())));
            net.offer(now, to, &k.to_le_bytes());
        }
        let end = t0 + Duration::from_secs(3600);
        got.extend(net.due(end).into_iter().map(|(_, b)| u32::from_le_bytes(b[..4].try_into().unwrap())));
        (got, net.stats())
    }

    #[test]
    fn a_perfect_network_delivers_everything_in_order() {
        let (got, stats) = run(NetemParams::default(), 100);
        assert_eq!(got, (0..100).collect::<Vec<_>>());
        assert_eq!((stats.lost, stats.duplicated, stats.delivered), (0, 0, 100));
    }

    #[test]
    fn loss_duplicates_and_reordering_come_at_their_rates() {
        let p = NetemParams { loss: 0.3, delay_ms: 50.0, jitter_ms: 20.0, reorder: 0.1, duplicate: 0.05 };
        let n = 20_000;
        let (got, stats) = run(p, n);
        let rate = |k: u64| k as f64 / f64::from(n);
        assert!((rate(stats.lost) - 0.3).abs() < 0.02, "{stats:?}");
        assert!((rate(stats.duplicated) / 0.7 - 0.05).abs() < 0.01, "{stats:?}");
        assert_eq!(stats.delivered, u64::from(n) - stats.lost + stats.duplicated);
        assert_eq!(got.len() as u64, stats.delivered);
        let overtaken = got.windows(2).filter(|w| w[1] < w[0]).count();
        assert!(overtaken > 100, "nothing was reordered: {overtaken}");
    }

    #[test]
    fn a_datagram_leaves_within_delay_plus_jitter() {
        let p = NetemParams { delay_ms: 50.0, jitter_ms: 20.0, ..Default::default() };
        let mut net = Netem::new(p, 1);
        let t0 = Instant::now();
        net.offer(t0, TO.parse().unwrap(), b"x");
        assert!(net.due(t0 + Duration::from_millis(29)).is_empty());
        assert_eq!(net.due(t0 + Duration::from_millis(71)).len(), 1);
    }
}
