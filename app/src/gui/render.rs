//! Offscreen rendering of the basestation through egui_kittest's wgpu
//! renderer: `touchline render`, docs and GUI tests; the tools alone too.

use super::{Basestation, CalibrationPanel, FieldLayers, LobAnalyzerPanel, SonarLabPanel, Tool, ViewSource};
use crate::setup::Setup;
use crate::tools::{KickLab, ToolError};
use egui_kittest::Harness;
use std::path::Path;

/// Frames run before the picture is taken, so that panel sizes settle
/// (panels measure their content in the first frames).
const SETTLE_FRAMES: usize = 4;

/// The harness builder for the whole basestation. egui_dock's splitters
/// carry no accessible name (0.22 gives no way to set one), so the check
/// that every widget has one is off where the dock is drawn; the panels'
/// own harnesses keep it.
pub fn dock_harness_builder(size: (u32, u32)) -> egui_kittest::HarnessBuilder<Basestation> {
    Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).with_accessibility_check(false)
}

/// A test harness showing the basestation at `size` points, fed by `source`
/// every frame. Tests query it by label; [`render_basestation_png`] renders it.
pub fn basestation_harness(source: &mut dyn ViewSource, size: (u32, u32)) -> Harness<'_, Basestation> {
    let mut harness = dock_harness_builder(size)
        .wgpu()
        .build_ui_state(move |ui, station: &mut Basestation| station.frame(ui, source), Basestation::default());
    harness.run_steps(SETTLE_FRAMES);
    harness
}

/// Renders the basestation offscreen with the field `layers` on and writes
/// it to `out` as PNG.
pub fn render_basestation_png(
    source: &mut dyn ViewSource,
    size: (u32, u32),
    layers: FieldLayers,
    out: &Path,
) -> anyhow::Result<()> {
    let mut harness = basestation_harness(source, size);
    harness.state_mut().field_mut().layers = layers;
    harness.run_steps(SETTLE_FRAMES);
    let image = harness.render().map_err(|e| anyhow::anyhow!("offscreen render failed: {e}"))?;
    image.save(out).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))
}

/// How often a layout's render takes a frame while the match warms up.
const LAYOUT_WARMUP_FRAME: std::time::Duration = std::time::Duration::from_millis(50);
/// How long a replay's plots may take to sample the log before the picture.
const SAMPLING_WAIT: std::time::Duration = std::time::Duration::from_secs(30);

/// Renders the whole window laid out as `preset` around `source` (a running
/// embedded match) after `warmup` of frames, so the plots have a history:
/// "Drive" drives robot 1 with its cursor, "Calibrate" auto-calibrates the
/// simulated camera, "Replay" replays the match's last hour from its middle.
pub fn render_layout_png(
    source: &mut dyn ViewSource,
    preset: super::Preset,
    size: (u32, u32),
    warmup: std::time::Duration,
    out: &Path,
) -> anyhow::Result<()> {
    use super::Preset;
    let replay = preset == Preset::Replay;
    let end = std::time::Instant::now() + warmup;
    if replay {
        // The log is the match's own: let it play before opening it.
        while std::time::Instant::now() < end {
            source.snapshot();
            std::thread::sleep(LAYOUT_WARMUP_FRAME);
        }
    }
    let last_hour = if replay { Some(source.last_hour().map_err(|e| anyhow::anyhow!(e))?) } else { None };
    let league = source.snapshot().league;
    let mut harness = dock_harness_builder(size).wgpu().build_ui_state(
        move |ui, station: &mut Basestation| station.frame(ui, source),
        Basestation::with_preset(preset),
    );
    {
        let s = harness.state_mut();
        match preset {
            Preset::Match => s.field_mut().layers = FieldLayers::all(),
            Preset::Drive => {
                (s.cursor.robot, s.cursor.power) = (Some(1), 0.7);
                s.spl_cursor.robot = 1;
            }
            Preset::Calibrate => {
                s.calibration.auto_calibrate();
                s.puppeteer.robot = 1;
                s.puppeteer.connected = true;
            }
            Preset::Replay => {}
        }
        if preset == Preset::Drive {
            let cursor = if league.league.is_humanoid() { super::Tool::SplCursor } else { super::Tool::Cursor };
            s.open(super::Tab::Tool(cursor));
        }
        if preset == Preset::Calibrate {
            s.open(super::Tab::Tool(super::Tool::CameraCalibration));
        }
    }
    if let Some(bytes) = last_hour {
        let s = harness.state_mut();
        s.player.open_bytes(bytes, "the last hour", league);
        harness.run_steps(SETTLE_FRAMES);
        let s = harness.state_mut();
        let middle = s.player.clock().map_or(0.0, |c| c.duration_s() / 2.0);
        s.player.seek_s(middle);
        let wait_end = std::time::Instant::now() + SAMPLING_WAIT;
        while harness.state().plots.values().any(|p| p.sampling()) && std::time::Instant::now() < wait_end {
            harness.run_steps(1);
            std::thread::sleep(LAYOUT_WARMUP_FRAME);
        }
    } else {
        while std::time::Instant::now() < end {
            harness.run_steps(1);
            std::thread::sleep(LAYOUT_WARMUP_FRAME);
        }
    }
    harness.run_steps(SETTLE_FRAMES);
    let image = harness.render().map_err(|e| anyhow::anyhow!("offscreen render failed: {e}"))?;
    image.save(out).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))
}

/// Renders the joint puppeteer connected to robot 1 of `source` (a hosted
/// SPL match): once its telemetry arrives, the motors disabled, the left
/// arm moved by hand between two captured poses; written to `out` as PNG.
pub fn render_puppeteer_png(source: &mut dyn ViewSource, size: (u32, u32), out: &Path) -> anyhow::Result<()> {
    let mut harness = basestation_harness(source, size);
    {
        let s = harness.state_mut();
        s.tool = Some(Tool::Puppeteer);
        s.puppeteer.robot = 1;
        s.puppeteer.connected = true;
    }
    let wait = |harness: &mut Harness<'_, Basestation>, done: &dyn Fn(&Basestation) -> bool| {
        let end = std::time::Instant::now() + std::time::Duration::from_secs(20);
        while !done(harness.state()) && std::time::Instant::now() < end {
            harness.run_steps(1);
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
    };
    wait(&mut harness, &|s| s.puppeteer.telemetry().is_some());
    if harness.state().puppeteer.telemetry().is_none() {
        anyhow::bail!("robot 1 sent no telemetry: is the source a hosted SPL match?");
    }
    harness.state_mut().puppeteer.set_motors(false);
    wait(&mut harness, &|s| s.puppeteer.telemetry().is_some_and(|t| !t.motors));
    harness.state_mut().puppeteer.capture();
    let arm = harness.state().puppeteer.model().joint_id("LShoulderPitch").map_or(0, |j| j.index());
    harness.state_mut().puppeteer.joint = arm;
    // One push of 25°: each push starts from the angle last reported.
    harness.state_mut().puppeteer.nudge_deg = 25.0;
    harness.state_mut().puppeteer.nudge(-1.0);
    let moved = |s: &Basestation| s.puppeteer.telemetry().is_some_and(|t| t.joints[arm].angle < -0.3);
    wait(&mut harness, &moved);
    harness.state_mut().puppeteer.capture();
    harness.run_steps(SETTLE_FRAMES);
    let image = harness.render().map_err(|e| anyhow::anyhow!("offscreen render failed: {e}"))?;
    image.save(out).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))
}

/// Renders the SPL cursor driving robot 1 of `source` (a hosted SPL match)
/// forward and turning, once its telemetry shows the walk; PNG to `out`.
pub fn render_spl_cursor_png(source: &mut dyn ViewSource, size: (u32, u32), out: &Path) -> anyhow::Result<()> {
    let mut harness = basestation_harness(source, size);
    {
        let s = harness.state_mut();
        s.tool = Some(Tool::SplCursor);
        s.spl_cursor.robot = 1;
        s.spl_cursor.driving = true;
        s.spl_cursor.x_percent = 60.0;
        s.spl_cursor.theta_percent = -20.0;
    }
    let end = std::time::Instant::now() + std::time::Duration::from_secs(20);
    let walking = |s: &Basestation| s.spl_cursor.last_telemetry().is_some_and(|t| t.walk.x > 0.5);
    while !walking(harness.state()) && std::time::Instant::now() < end {
        harness.run_steps(1);
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    if !walking(harness.state()) {
        anyhow::bail!("robot 1 never reported the walk: is the source a hosted SPL match?");
    }
    harness.run_steps(SETTLE_FRAMES);
    let image = harness.render().map_err(|e| anyhow::anyhow!("offscreen render failed: {e}"))?;
    image.save(out).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))
}

/// A harness showing the sonar lab `panel` alone at `size` points.
pub fn sonar_lab_harness(panel: SonarLabPanel, size: (u32, u32)) -> Harness<'static, SonarLabPanel> {
    let mut harness = Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).wgpu().build_ui_state(
        |ui, panel: &mut SonarLabPanel| {
            egui::CentralPanel::default_margins().show(ui, |ui| panel.show(ui));
        },
        panel,
    );
    harness.run_steps(SETTLE_FRAMES);
    harness
}

/// A harness showing the lob analyzer `panel` alone at `size` points.
pub fn lob_analyzer_harness(panel: LobAnalyzerPanel, size: (u32, u32)) -> Harness<'static, LobAnalyzerPanel> {
    let mut harness = Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).wgpu().build_ui_state(
        |ui, panel: &mut LobAnalyzerPanel| {
            egui::CentralPanel::default_margins().show(ui, |ui| panel.show(ui));
        },
        panel,
    );
    harness.run_steps(SETTLE_FRAMES);
    harness
}

/// A harness showing the camera calibration `panel` alone at `size`
/// points, in the dark theme.
pub fn calibration_panel_harness(panel: CalibrationPanel, size: (u32, u32)) -> Harness<'static, CalibrationPanel> {
    let mut harness = Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).wgpu().build_ui_state(
        |ui, panel: &mut CalibrationPanel| {
            egui::CentralPanel::default_margins().show(ui, |ui| panel.show(ui));
        },
        panel,
    );
    harness.ctx.set_theme(egui::Theme::Dark);
    harness.run_steps(SETTLE_FRAMES);
    harness
}

/// A harness showing the cursor `panel` alone on `view`.
pub fn cursor_panel_harness(
    panel: super::cursor_panel::CursorPanel,
    view: crate::station::view::StationView,
    size: (u32, u32),
) -> Harness<'static, super::cursor_panel::CursorPanel> {
    use super::Panel;
    let mut harness = Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).wgpu().build_ui_state(
        move |ui, panel: &mut super::cursor_panel::CursorPanel| {
            egui::CentralPanel::default_margins().show(ui, |ui| panel.ui(ui, &view));
        },
        panel,
    );
    harness.run_steps(SETTLE_FRAMES);
    harness
}

/// The station's view of an embedded match once `robot` has reported its body.
fn cursor_view(setup: &Setup, robot: u8) -> Result<crate::station::view::StationView, ToolError> {
    let mut source = crate::runtime::embedded::EmbeddedMatch::start(setup, 1).map_err(ToolError::Runtime)?;
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    loop {
        let view = source.snapshot();
        // A second report, so the heading and odometry have moved on from rest.
        if view.telemetry.get(&robot).is_some_and(|t| t.time > 3.0) {
            return Ok(view);
        }
        if std::time::Instant::now() > deadline {
            return Err(ToolError::Runtime(anyhow::anyhow!("robot {robot} never reported its body")));
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Renders `tool` alone to `out` (PNG): the sonar lab after playing its
/// default scenario with the sections shown, the lob analyzer after the
/// calibration capture with `setup`'s ball and flight.
pub fn render_tool_png(tool: Tool, setup: &Setup, size: (u32, u32), out: &Path) -> Result<(), ToolError> {
    let image = match tool {
        Tool::SonarLab => {
            let mut panel = SonarLabPanel::default();
            panel.show_sections = true;
            panel.run();
            if let Some(e) = &panel.error {
                return Err(ToolError::Usage(e.clone()));
            }
            sonar_lab_harness(panel, size).render()
        }
        Tool::LobAnalyzer => {
            let mut panel = LobAnalyzerPanel::new(Ok(KickLab::new(&setup.profile, &setup.sim)?));
            panel.capture();
            // A mid-power kick: a long flight in the scan view.
            panel.select_kick(panel.kicks().len() / 2);
            lob_analyzer_harness(panel, size).render()
        }
        Tool::Puppeteer | Tool::SplCursor => {
            return Err(ToolError::Usage("the SPL remote tools render with a hosted SPL match".into()));
        }
        Tool::LeagueMonitor => {
            let mut view = crate::station::view::StationView::empty(setup.profile.clone());
            view.league_monitor = Some(league_monitor_demo());
            league_monitor_harness(super::LeagueMonitorPanel::default(), view, size).render()
        }
        Tool::ColourCalibration => {
            super::colour_calibration_panel::harness(super::ColourCalibrationPanel::default(), size).render()
        }
        Tool::RobotEye => super::robot_eye_panel::harness(super::RobotEyePanel::default(), size).render(),
        Tool::CameraCalibration => {
            // The bottom camera, calibrated: the grid lies on the chessboard.
            let mut panel = CalibrationPanel::default();
            panel.auto_calibrate();
            calibration_panel_harness(panel, size).render()
        }
        Tool::Cursor => {
            let view = cursor_view(setup, 1)?;
            let mut panel = super::cursor_panel::CursorPanel::default();
            (panel.robot, panel.power) = (Some(1), 0.7);
            cursor_panel_harness(panel, view, size).render()
        }
    }
    .map_err(|e| anyhow::anyhow!("offscreen render failed: {e}"))?;
    image.save(out).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
    Ok(())
}

/// A harness showing the league monitor `panel` alone on `view`.
pub fn league_monitor_harness(
    panel: super::LeagueMonitorPanel,
    view: crate::station::view::StationView,
    size: (u32, u32),
) -> Harness<'static, super::LeagueMonitorPanel> {
    use super::Panel;
    let mut harness = Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).wgpu().build_ui_state(
        move |ui, panel: &mut super::LeagueMonitorPanel| {
            egui::CentralPanel::default_margins().show(ui, |ui| panel.ui(ui, &view));
        },
        panel,
    );
    harness.run_steps(SETTLE_FRAMES);
    harness
}

/// Renders the league monitor panel on `view` to `out` (PNG).
pub fn render_league_monitor_png(
    view: crate::station::view::StationView,
    size: (u32, u32),
    out: &Path,
) -> anyhow::Result<()> {
    let image = league_monitor_harness(super::LeagueMonitorPanel::default(), view, size)
        .render()
        .map_err(|e| anyhow::anyhow!("offscreen render failed: {e}"))?;
    image.save(out).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))
}

/// A picture for `render --panel league-monitor`: a v20 game, team 5
/// against team 12, five robots each, taken in as the datagrams a
/// GameController sends its monitors, through the same decoder.
pub fn league_monitor_demo() -> crate::station::league_monitor::LeagueMonitorView {
    use std::net::Ipv4Addr;
    use touchline_net::referee::gamecontroller::monitor::{ForwardedStatus, encode_forwarded_status};
    use touchline_net::referee::gamecontroller::{
        Colour, ControlPacket, GamePhase, GcVersion, MAX_PLAYERS, Penalty, ReturnPacket, RobotInfo, SetPlay, State,
        TeamInfo, encode_control,
    };
    use touchline_net::referee::league_monitor::{MonitorChannel, read_datagram};
    let v = GcVersion::V20;
    let team = |team_number, field_player_colour, goalkeeper_colour, score, message_budget| TeamInfo {
        team_number,
        field_player_colour,
        goalkeeper_colour,
        goalkeeper: 1,
        score,
        penalty_shot: 0,
        single_shots: 0,
        message_budget,
        players: [RobotInfo::new(Penalty::NONE, 0, v); MAX_PLAYERS],
    };
    let mut away = team(12, Colour::RED, Colour::BLACK, 0, 11902);
    away.players[2] = RobotInfo::new(Penalty::PUSHING, 23, v);
    let control = ControlPacket {
        version: v,
        packet_number: 117,
        players_per_team: 5,
        competition_phase: None,
        competition_type: 0,
        stopped: Some(false),
        game_phase: GamePhase::NORMAL,
        state: State::PLAYING,
        set_play: SetPlay::CORNER_KICK,
        first_half: true,
        kicking_team: Some(12),
        secs_remaining: 412,
        secondary_time: 18,
        teams: [team(5, Colour::BLUE, Colour::YELLOW, 1, 11873), away],
    };
    // Each team in its own frame, mm and rad: a keeper, two defenders, two forwards.
    let poses = [
        [-4300.0, 0.0, 0.0],
        [-2800.0, 1200.0, -0.3],
        [-2600.0, -1300.0, 0.4],
        [-600.0, 900.0, 0.1],
        [800.0, -400.0, 2.6],
    ];
    // One ball at team 5's corner (team 12 kicks), seen by each robot from where it stands, mm.
    let ball_seen_from = |pose: &[f32; 3], team: usize| {
        let (x, y) = if team == 0 { (-4400.0f32, 2900.0f32) } else { (4400.0, -2900.0) };
        let (dx, dy) = (x - pose[0], y - pose[1]);
        let (s, c) = pose[2].sin_cos();
        [dx * c + dy * s, -dx * s + dy * c]
    };
    let mut m = crate::station::league_monitor::LeagueMonitorView::new(Some("127.0.0.1:3636".into()));
    let now = 100.0;
    let take = |m: &mut crate::station::league_monitor::LeagueMonitorView, channel, bytes: &[u8], at| {
        m.take(channel, read_datagram(channel, bytes).as_ref(), at);
    };
    if let Ok(bytes) = encode_control(&control) {
        take(&mut m, MonitorChannel::Control, &bytes, now);
    }
    for (t, team_number) in [5u8, 12].into_iter().enumerate() {
        for (i, pose) in poses.iter().enumerate() {
            let pose = [pose[0], pose[1] + 150.0 * t as f32, pose[2]];
            let player = i as u8 + 1;
            let status = ReturnPacket {
                player_number: player,
                team_number,
                fallen: team_number == 5 && player == 4,
                pose,
                ball_age: if player == 1 { -1.0 } else { 0.2 * f32::from(player) },
                ball: ball_seen_from(&pose, t),
            };
            let robot_address = Ipv4Addr::new(127, 0, team_number, player);
            let bytes = encode_forwarded_status(&ForwardedStatus { robot_address, status });
            take(&mut m, MonitorChannel::Status, &bytes, now + 0.1 * f64::from(player));
        }
        for len in [120, 388, 240] {
            take(&mut m, MonitorChannel::TeamMessage(team_number), &vec![0; len + usize::from(team_number)], now);
        }
    }
    m.requests_sent = 51;
    m.mark_shown(now + 1.0);
    m
}
