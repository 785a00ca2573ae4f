//! The station as the league monitor (DESIGN.md "GameController monitor
//! side"): its sockets ([`LeagueMonitor`]) polled with the team network's,
//! every datagram logged raw on `/station/monitor` and taken into the
//! view's [`LeagueMonitorView`], and the headless run that reports it.

use super::league_monitor::{LeagueMonitorReport, LeagueMonitorView};
use super::{Station, StationReport, headless_end, headless_wait};
use serde::Serialize;
use std::time::{Duration, Instant};
use touchline_net::referee::league_monitor::LeagueMonitor;
use touchline_net::team::unix_now_us;

const US_PER_S: f64 = 1e6;
/// Longest the headless station blocks in one receive while it monitors,
/// so the monitor's sockets are read well within a GUI frame's time.
const POLL: Duration = Duration::from_millis(10);

/// The monitor's sockets and the steady clock its requests are timed on.
pub struct MonitorLink {
    monitor: LeagueMonitor,
    started: Instant,
}

/// Unix time, s: the clock the monitor's picture is kept in, so that its
/// times compare with other processes' (and a log's).
pub(super) fn unix_now_s() -> f64 {
    unix_now_us() as f64 / US_PER_S
}

impl Station {
    /// Monitors the GameController `monitor` asks (and both teams' robots).
    pub fn with_league_monitor(mut self, monitor: LeagueMonitor) -> Self {
        self.view.league_monitor = Some(LeagueMonitorView::new(Some(monitor.gamecontroller().to_string())));
        self.league_monitor = Some(MonitorLink { monitor, started: Instant::now() });
        self
    }

    pub fn league_monitor(&self) -> Option<&LeagueMonitor> {
        self.league_monitor.as_ref().map(|l| &l.monitor)
    }

    /// Asks the GameController when due, and takes in and logs what came.
    pub(super) fn poll_league_monitor(&mut self) {
        let Some(link) = self.league_monitor.as_mut() else { return };
        let datagrams = link.monitor.poll(link.started.elapsed().as_secs_f64());
        let now_us = unix_now_us();
        let view = self.view.league_monitor.get_or_insert_with(LeagueMonitorView::default);
        view.requests_sent = link.monitor.stats().requests_sent;
        for d in &datagrams {
            view.take(d.channel, d.heard.as_ref(), now_us as f64 / US_PER_S);
            if let Some(log) = self.log.as_mut() {
                log.record_monitor(d.channel, &d.bytes, now_us.saturating_mul(1000));
            }
        }
    }
}

/// `station --headless --monitor --json`: the station's figures and the monitor's.
#[derive(Debug, Serialize)]
pub struct HeadlessMonitorReport {
    #[serde(flatten)]
    pub station: StationReport,
    pub monitor: Option<LeagueMonitorReport>,
}

/// [`super::run_headless`] while monitoring: after every receive the
/// picture is refreshed, as a GUI frame would, so each robot counts as shown then.
pub fn run_headless_with_monitor(station: &mut Station, seconds: f64) -> HeadlessMonitorReport {
    let end = headless_end(seconds);
    while let Some(wait) = headless_wait(end, POLL) {
        station.poll(wait);
        station.view();
    }
    let monitor = station.view().league_monitor.as_ref().map(LeagueMonitorView::report);
    HeadlessMonitorReport { station: station.report(), monitor }
}
