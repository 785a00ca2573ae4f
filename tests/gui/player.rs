//! The log player in the basestation, driven by egui_kittest: opening a log
//! (a merged file, a crashed run's recovered segments, the last hour),
//! stepping frames by button and key, jumping to a marker, going back to live.

use egui::Key;
use egui_kittest::kittest::Queryable;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use touchline_agent::league::LeagueProfile;
use touchline_agent::messages::{RefereePhase, RefereeSignal, SetPiece};
use touchline_agent::worldstate::{SharedState, TeamColour};
use touchline_app::gui::player_panel::file_dialog::{OPEN_LABEL, browse_label};
use touchline_app::gui::player_panel::{OPEN_LOG_TITLE, RECENT_LOGS, RECENT_LOGS_LABEL, RecentFiles};
use touchline_app::gui::{Basestation, ViewSource, basestation_harness};
use touchline_app::remote::team_control::ControlCommand;
use touchline_app::station::view::StationView;
use touchline_net::codec::RefereeRelay;
use touchline_net::log::message::LogRecord;
use touchline_net::log::recorder::{LogRecorder, RecorderParams};
use touchline_net::log::writer::LogWriter;
use touchline_net::team::TeamMessage;

const SIZE: (u32, u32) = (1280, 800);
const MS: u64 = 1_000_000;
const T0: u64 = 1_765_000_000_000_000_000;

fn league() -> Arc<LeagueProfile> {
    Arc::new(LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").unwrap())
}

/// Robots 1 and 2 at 10 Hz for 3 s, and a goal for cyan at 1.5 s.
fn records() -> Vec<LogRecord> {
    let mut out = Vec::new();
    for k in 0..30u64 {
        let t = T0 + k * 100 * MS;
        for id in [1, 2] {
            let mut s = SharedState::default();
            s.robot.id = id;
            s.robot.battery = 1.0;
            s.robot.pose.position.x = k as f64 * 0.1 - f64::from(id);
            out.push(LogRecord::new(&TeamMessage::Shared(s), t, t));
        }
        if k % 5 == 0 {
            let signal = RefereeSignal {
                phase: RefereePhase::Play,
                set_piece: SetPiece::KickOff,
                kicker: Some(TeamColour::Cyan),
                score_cyan: u8::from(k >= 15),
                score_magenta: 0,
                penalized: false,
            };
            out.push(LogRecord::new(&TeamMessage::Referee(RefereeRelay { robot: 0, signal }), t, t));
        }
    }
    out
}

fn mcap_bytes() -> Vec<u8> {
    let mut w = LogWriter::new(Cursor::new(Vec::new()), RecorderParams::builtin().merged_options()).unwrap();
    for r in records() {
        w.write(&r).unwrap();
    }
    w.finish().unwrap().into_inner()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gui-player-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The live side: an empty team, its commands kept, its last hour a log.
struct Live {
    league: Arc<LeagueProfile>,
    last_hour: Vec<u8>,
    commands: Vec<ControlCommand>,
}

impl Live {
    fn new() -> Self {
        Live { league: league(), last_hour: mcap_bytes(), commands: Vec::new() }
    }
}

impl ViewSource for Live {
    fn snapshot(&mut self) -> StationView {
        let mut view = StationView::empty(self.league.clone());
        view.source = "live stub".into();
        view
    }
    fn command(&mut self, command: ControlCommand) {
        self.commands.push(command);
    }
    fn last_hour(&mut self) -> Result<Vec<u8>, String> {
        Ok(self.last_hour.clone())
    }
}

fn open_file(harness: &mut egui_kittest::Harness<'_, Basestation>, path: &Path) {
    harness.get_by_label("Log").click();
    harness.run_steps(2);
    harness.get_by_label("Log file").click();
    harness.run_steps(1);
    harness.get_by_label("Log file").type_text(&path.display().to_string());
    harness.run_steps(1);
    harness.get_by_label("Open").click();
    harness.run_steps(3);
}

fn open_last_hour(harness: &mut egui_kittest::Harness<'_, Basestation>) {
    harness.get_by_label("Log").click();
    harness.run_steps(2);
    harness.get_by_label("The last hour").click();
    harness.run_steps(3);
}

#[test]
fn a_frame_step_changes_the_time_shown_by_button_and_by_key() {
    let dir = temp_dir("step");
    let file = dir.join("match.mcap");
    std::fs::write(&file, mcap_bytes()).unwrap();
    let mut live = Live::new();
    let mut harness = basestation_harness(&mut live, SIZE);
    open_file(&mut harness, &file);
    assert!(harness.state().player.is_replaying(), "{:?}", harness.state().player.message);
    harness.get_by_label("0:00.0 / 0:02.9");
    // Every panel shows the log: the status corner names it and its robots.
    harness.get_by_label("log match.mcap");
    harness.get_by_label("robots 1 2");
    harness.get_by_label("+100 ms").click();
    harness.run_steps(2);
    harness.get_by_label("0:00.1 / 0:02.9");
    harness.key_press(Key::ArrowRight);
    harness.run_steps(2);
    harness.get_by_label("0:00.2 / 0:02.9");
    harness.key_press_modifiers(egui::Modifiers::SHIFT, Key::ArrowRight);
    harness.run_steps(2);
    harness.get_by_label("0:01.2 / 0:02.9");
    harness.get_by_label("−1 s").click();
    harness.run_steps(2);
    harness.get_by_label("0:00.2 / 0:02.9");
    let x = harness.state().player.clock().map(|c| c.cursor_ns() - T0);
    assert_eq!(x, Some(200 * MS));
    drop(harness);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_crashed_runs_recovered_log_opens_in_the_player() {
    let dir = temp_dir("recover");
    let segments = dir.join("segments");
    let mut recorder = LogRecorder::open(&segments, RecorderParams::builtin()).unwrap();
    for r in records() {
        let t = r.log_time_ns;
        recorder.record(r).unwrap();
        recorder.tick(t).unwrap();
    }
    recorder.tick(T0 + 10_000 * MS).unwrap();
    // A crash: the recorder never finishes, so no merged file exists.
    std::mem::forget(recorder);
    let recovered = dir.join("recovered.mcap");
    touchline_net::log::recover::recover(&segments, &recovered, RecorderParams::builtin().merged_options()).unwrap();
    let mut live = Live::new();
    let mut harness = basestation_harness(&mut live, SIZE);
    open_file(&mut harness, &recovered);
    harness.get_by_label("log recovered.mcap");
    harness.get_by_label("robots 1 2");
    harness.get_by_label("0:00.0 / 0:02.9");
    harness.key_press(Key::End);
    harness.run_steps(2);
    harness.get_by_label("0:02.9 / 0:02.9");
    drop(harness);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_last_hour_replays_and_a_marker_click_jumps_to_the_goal() {
    let mut live = Live::new();
    let mut harness = basestation_harness(&mut live, SIZE);
    open_last_hour(&mut harness);
    harness.get_by_label("the last hour");
    // The markers come from a thread reading the whole log.
    for _ in 0..200 {
        if harness.query_by_label_contains("Markers (2)").is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
        harness.run_steps(1);
    }
    harness.get_by_label_contains("Markers (2)").click();
    harness.run_steps(2);
    harness.get_by_label_contains("Goal Cyan: 1 : 0").click();
    harness.run_steps(2);
    harness.get_by_label("0:01.5 / 0:02.9");
    harness.get_by_label_contains("Cyan 1 : 0 Magenta");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("player.png");
    harness.render().unwrap().save(&out).unwrap();
    // Space plays, and the button says so.
    harness.key_press(Key::Space);
    harness.run_steps(1);
    harness.get_by_label("Pause");
    drop(harness);
}

#[test]
fn team_control_is_off_in_a_replay_and_back_on_live() {
    let mut live = Live::new();
    let mut harness = basestation_harness(&mut live, SIZE);
    open_last_hour(&mut harness);
    // A disabled switch sends nothing.
    harness.get_by_label("All OFF").click();
    harness.run_steps(2);
    harness.get_by_label("Log").click();
    harness.run_steps(2);
    harness.get_by_label("Back to live").click();
    harness.run_steps(3);
    harness.get_by_label("live stub");
    assert!(!harness.state().player.is_replaying());
    harness.get_by_label("All OFF").click();
    harness.run_steps(2);
    drop(harness);
    assert_eq!(live.commands, [ControlCommand::Running { robot: None, on: false }]);
}

#[test]
fn a_marked_clip_previews_and_exports_as_a_new_log() {
    let dir = temp_dir("clip");
    let file = dir.join("match.mcap");
    std::fs::write(&file, mcap_bytes()).unwrap();
    let out = dir.join("clip.mcap");
    let mut live = Live::new();
    let mut harness = basestation_harness(&mut live, SIZE);
    open_file(&mut harness, &file);
    harness.key_press_modifiers(egui::Modifiers::SHIFT, Key::ArrowRight);
    harness.run_steps(1);
    harness.get_by_label("In").click();
    harness.run_steps(1);
    harness.key_press_modifiers(egui::Modifiers::SHIFT, Key::ArrowRight);
    harness.run_steps(1);
    harness.get_by_label("Out").click();
    harness.run_steps(1);
    harness.get_by_label("0:01.0 → 0:02.0");
    harness.get_by_label("Preview").click();
    harness.run_steps(1);
    assert!(harness.state().player.clock().is_some_and(|c| c.preview && c.playing));
    harness.state_mut().player.clip_path = out.display().to_string();
    harness.get_by_label("Export clip").click();
    harness.run_steps(2);
    let message = harness.state().player.message.clone().unwrap_or_default();
    assert!(message.starts_with("clip written"), "{message}");
    drop(harness);
    let clip = touchline_net::log::reader::LogReader::open(&out).unwrap();
    assert_eq!(clip.robots(), [1, 2]);
    assert!((clip.duration_s() - 1.0).abs() < 1e-6, "{}", clip.duration_s());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_log_opens_through_the_file_dialog_and_joins_the_recent_logs() {
    let dir = temp_dir("dialog");
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    let file = logs.join("match.mcap");
    std::fs::write(&file, mcap_bytes()).unwrap();
    std::fs::write(dir.join("notes.txt"), "not a log").unwrap();
    let mut live = Live::new();
    let mut harness = basestation_harness(&mut live, SIZE);
    // The dialog starts in the folder typed in the field.
    harness.get_by_label("Log").click();
    harness.run_steps(2);
    harness.get_by_label("Log file").click();
    harness.run_steps(1);
    harness.get_by_label("Log file").type_text(&dir.display().to_string());
    harness.run_steps(1);
    harness.get_by_label(&browse_label("Log file")).click();
    harness.run_steps(3);
    harness.get_by_label(OPEN_LOG_TITLE);
    assert!(harness.query_by_label("notes.txt").is_none(), "only MCAP logs are listed");
    // "Open" on a folder goes into it; on a file opens it.
    harness.get_by_label("logs").click();
    harness.run_steps(2);
    harness.get_by_label(OPEN_LABEL).click();
    harness.run_steps(2);
    harness.get_by_label("match.mcap").click();
    harness.run_steps(2);
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("file_dialog_over_player.png");
    harness.render().unwrap().save(&out).unwrap();
    harness.get_by_label(OPEN_LABEL).click();
    harness.run_steps(3);
    assert!(harness.state().player.is_replaying(), "{:?}", harness.state().player.message);
    assert!(harness.query_by_label(OPEN_LOG_TITLE).is_none(), "the dialog closed");
    harness.get_by_label("log match.mcap");
    harness.get_by_label("0:00.0 / 0:02.9");
    assert_eq!(harness.state().player.path, file.display().to_string());
    assert_eq!(RecentFiles::get(&harness.ctx).paths(RECENT_LOGS), std::slice::from_ref(&file));
    // The Log menu lists it under the recent logs.
    harness.get_by_label("Log").click();
    harness.run_steps(2);
    harness.get_by_label(RECENT_LOGS_LABEL).click();
    harness.run_steps(2);
    harness.get_by_label("match.mcap");
    drop(harness);
    let _ = std::fs::remove_dir_all(dir);
}
