//! `touchline` with no subcommand: the basestation window on the robots
//! already on the team network, or on a match it hosts itself; and what the
//! GUI station shares with `touchline station`: its log, its team and its window.

use super::{Failure, spl_profile};
use crate::gui::{ViewSource, WindowRequest, run_gui};
use crate::runtime::deferred::DeferredSource;
use crate::runtime::embedded::{EmbeddedMatch, LiveStation};
use crate::runtime::spl_embedded::SplEmbedded;
use crate::setup::Setup;
use crate::station::Station;
use crate::station::log::StationLog;
use std::time::Duration;
use touchline_net::log::recorder::RecorderParams;

/// How long the GUI listens for real robots before it hosts a match itself.
const PROBE_FOR_ROBOTS: Duration = Duration::from_millis(1500);

/// No subcommand: the basestation window (`spl`: the global `--spl`).
pub(super) fn run(
    setup: &Setup,
    spl: bool,
    open_gui_log: impl Fn() -> Result<Option<StationLog>, Failure>,
    shot: WindowRequest,
) -> Result<(), Failure> {
    // From the start: a SIGTERM while it listens for robots still closes it
    // as closing the window does, once the window is up.
    crate::station::stop_on_termination()?;
    let log = open_gui_log()?;
    let league = if spl { spl_profile()? } else { setup.profile.clone() };
    let setup = setup.clone();
    // The window opens at once; the listening and the match start behind it.
    let source = DeferredSource::start(league, move || find_source(&setup, spl, log).map_err(|e| e.to_string()));
    open_gui(Box::new(source), shot)?;
    Ok(())
}

/// Robots already talking on the team port: their station; none: a match
/// hosted here, on the SPL field with `spl`.
fn find_source(setup: &Setup, spl: bool, log: Option<StationLog>) -> anyhow::Result<Box<dyn ViewSource>> {
    let addr = setup.team.network.station;
    let live = match Station::listen_for_team(addr, setup.profile.clone(), PROBE_FOR_ROBOTS) {
        Ok(live) => live,
        Err(e) => {
            eprintln!(
                "the team's station port {addr} is not free ({e}): another station may be running; \
                 hosting a simulated match instead"
            );
            None
        }
    };
    Ok(match live {
        Some(station) => {
            let station = for_team(with_log(station, log), setup);
            Box::new(LiveStation { station, refbox: None })
        }
        None if spl => Box::new(SplEmbedded::start(spl_profile()?, 1, log, &setup.team)?),
        None => {
            setup.check_simulated_team()?;
            Box::new(EmbeddedMatch::start_with_log(setup, 1, log)?)
        }
    })
}

/// The GUI's always-on log: in `dir`, or the default directory; none when
/// told so. A default directory that cannot be made is reported, not fatal.
pub(super) fn gui_log(dir: Option<&std::path::Path>, off: bool) -> Result<Option<StationLog>, Failure> {
    if off {
        return Ok(None);
    }
    let (dir, explicit) = match dir {
        Some(d) => (d.to_path_buf(), true),
        None => match crate::station::log::default_log_dir() {
            Some(d) => (d, false),
            None => {
                eprintln!("no log directory (set TOUCHLINE_LOG_DIR or --log-dir): recording nothing");
                return Ok(None);
            }
        },
    };
    match StationLog::open(&dir, RecorderParams::builtin()) {
        Ok(log) => {
            eprintln!("recording into {}", dir.display());
            Ok(Some(log))
        }
        Err(e) if explicit => Err(Failure::Usage(format!("--log-dir {}: {e}", dir.display()))),
        Err(e) => {
            eprintln!("not recording: {}: {e}", dir.display());
            Ok(None)
        }
    }
}

/// The station of this team: it signs its commands with the team key, and
/// in the SPL its referee buttons drive a GameController that knows our
/// team's number and colour.
pub(super) fn for_team(mut station: Station, setup: &Setup) -> Station {
    station.serve_team(&setup.team);
    if setup.profile.league.is_humanoid() {
        station.with_gamecontroller(
            crate::referee::spl::gamecontroller_params(setup.profile.league),
            Some((setup.team.team_number, setup.team.team)),
        )
    } else {
        station
    }
}

pub(super) fn with_log(station: Station, log: Option<StationLog>) -> Station {
    match log {
        Some(log) => station.with_log(log),
        None => station,
    }
}

/// The basestation window; with a screenshot request it photographs itself and closes.
pub(super) fn open_gui(source: Box<dyn ViewSource>, window: WindowRequest) -> Result<(), Failure> {
    run_gui(source, window).map_err(Failure::Runtime)
}
