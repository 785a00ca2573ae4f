//! The GUI's station records by default: an embedded match's traffic and its
//! referee's calls reach the last-hour ring, which replays, and a normal end
//! merges the segments into one match file.

use std::path::PathBuf;
use std::time::{Duration, Instant};
use touchline_app::gui::ViewSource;
use touchline_app::log::replay::LogReplay;
use touchline_app::runtime::embedded::EmbeddedMatch;
use touchline_app::station::log::StationLog;
use touchline_net::log::message::Topic;
use touchline_net::log::reader::LogReader;
use touchline_net::log::recorder::RecorderParams;

#[test]
fn the_embedded_match_records_replays_its_last_hour_and_merges_on_exit() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("embedded-log-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let setup = touchline_app::setup::Setup::load(None).unwrap();
    let log = StationLog::open(&dir, RecorderParams::builtin()).unwrap();
    let mut source = EmbeddedMatch::start_with_log(&setup, 3, Some(log)).unwrap();
    // Two seconds of a match with every robot heard (20 s only when broken).
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut heard_at = None;
    loop {
        let view = source.snapshot();
        if view.robots.len() == 5 && heard_at.is_none() {
            heard_at = Some(Instant::now());
        }
        if heard_at.is_some_and(|t| t.elapsed() > Duration::from_secs(2)) {
            break;
        }
        assert!(Instant::now() < deadline, "the embedded match never showed five robots");
        std::thread::sleep(Duration::from_millis(20));
    }
    let bytes = source.last_hour().unwrap();
    let mut replay = LogReplay::from_bytes(bytes, "the last hour", setup.profile.clone()).unwrap();
    let end = replay.end_ns();
    let view = replay.view_at(end).unwrap();
    assert_eq!(view.robots.len(), 5, "the last hour holds every robot");
    assert!(view.referee.is_some(), "the hosted referee's call is in the log");
    drop(source);
    let merged: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("match-")))
        .collect();
    assert_eq!(merged.len(), 1, "one merged match file in {dir:?}");
    let reader = LogReader::open(&merged[0]).unwrap();
    let info = reader.info();
    assert_eq!(info.robots, [1, 2, 3, 4, 5]);
    // At 10 Hz a robot shares at least 20 times in two seconds.
    assert!(reader.times(Topic::Shared(1)).len() >= 20);
    assert!(!reader.times(Topic::Referee).is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}
