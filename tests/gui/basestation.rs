//! The basestation GUI driven by egui_kittest: widgets found by label, and
//! a rendered snapshot kept under tests/snapshots/.

use egui_kittest::SnapshotOptions;
use egui_kittest::kittest::Queryable;
use std::path::PathBuf;
use std::sync::Arc;
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::frames::{Field, Point2, Point3, Pose2, Robot, Vec2};
use touchline_agent::league::{LeagueProfile, LineFeature};
use touchline_agent::messages::{RefereePhase, RefereeSignal, SetPiece};
use touchline_agent::worldstate::{
    BallRecord, Behaviour, Coordination, GoalColour, ObstacleRecord, PassLine, RobotFlags, RobotRecord, Role,
    SharedState, TeamColour,
};
use touchline_app::gui::{FIELD_VIEW_LABEL, FieldLayers, Tab, ViewSource, basestation_harness, render_basestation_png};
use touchline_app::referee::manual::RefereeCall;
use touchline_app::remote::team_control::ControlCommand;
use touchline_app::station::view::{RobotEntry, StationView};
use touchline_net::referee::refbox::Command;
use touchline_sim::{GroundTruth, TruthRobot};

const SIZE: (u32, u32) = (1280, 800);

/// Per-pixel colour tolerance: Mesa's llvmpipe and GPU drivers differ in
/// anti-aliasing, so allow a little more than the default 0.6.
const SNAPSHOT_THRESHOLD: f32 = 2.0;
/// Pixels allowed over the threshold, for edge pixels of thin lines.
const SNAPSHOT_MAX_FAILED_PIXELS: usize = 50;

/// Points every `step` metres along the field markings within `range` of `from`.
fn marking_points(league: &LeagueProfile, from: Point2<Field>, range: f64, step: f64) -> Vec<Point2<Field>> {
    let mut out = Vec::new();
    for feature in league.line_features() {
        let (length, at): (f64, Box<dyn Fn(f64) -> Point2<Field>>) = match feature {
            LineFeature::Segment { a, b } => (a.distance(b), Box::new(move |t| a.lerp(b, t))),
            LineFeature::Arc { centre, radius, start, sweep } => {
                (radius * sweep.abs(), Box::new(move |t| centre + Vec2::from_angle(start + sweep * t) * radius))
            }
        };
        let n = (length / step).ceil().max(1.0) as usize;
        out.extend((0..=n).map(|i| at(i as f64 / n as f64)).filter(|p| p.distance(from) <= range));
    }
    out
}

/// What robot `id` would report about its world model: the line points it
/// saw from its true pose (so the station's projection through the belief
/// shows the localization error), its ball measurement, the outlines of the
/// opponents near it and, for the goalkeeper, a lob on its way in.
fn demo_detail(
    league: &LeagueProfile,
    id: u8,
    true_pose: Pose2,
    ball: Point2<Field>,
    opponents: &[(u16, Point2<Field>)],
) -> WorldModelDetail {
    let line_points: Vec<Point2<Robot>> =
        marking_points(league, true_pose.position, 4.0, 0.35).into_iter().map(|p| true_pose.to_robot(p)).collect();
    let measured = Point2::new(ball.x + 0.06, ball.y - 0.04);
    let obstacles = opponents
        .iter()
        .filter(|(_, at)| at.distance(true_pose.position) < 5.0)
        .map(|&(track, at)| {
            // The visible border: a chord across the robot, square to the view.
            let side = (at - true_pose.position).normalized().perp() * 0.22;
            ObstacleOutline { left: at + side, right: at - side, id: track }
        })
        .collect();
    let (trajectory, crossing) = if id == 1 {
        // A lob from (-3, 1.5) into the goal mouth a second later, sampled each 0.1 s.
        let samples = (0..=10)
            .map(|k| f64::from(k) * 0.1)
            .map(|t| Point3::new(-3.0 - 6.0 * t, 1.5 - 1.44 * t, 0.2 + 5.0 * t - 4.9 * t * t));
        (samples.collect(), Some(Point2::new(-9.0, 0.06)))
    } else {
        (Vec::new(), None)
    };
    WorldModelDetail {
        robot: id,
        agent_time: 12.4,
        line_points,
        ball_measurements: vec![true_pose.to_robot(measured)],
        obstacles,
        trajectory,
        crossing,
    }
}

/// A hand-made, fixed view: five cyan robots, a ball, obstacles, a referee
/// call and the simulator's ground truth (opponents included), with each
/// robot's world-model detail.
struct DemoSource {
    view: StationView,
}

impl DemoSource {
    fn new() -> Self {
        let league = LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").unwrap();
        let mut view = StationView::empty(Arc::new(league));
        let ball = Point2::new(2.4, -1.1);
        let ball_velocity = Vec2::new(1.5, 0.8);
        let team = [
            (1, Role::Goalie, Behaviour::Guard, Pose2::new(-8.3, 0.2, 0.0), 0.92, 80.0),
            (2, Role::Midfielder, Behaviour::MoveToPoint, Pose2::new(-3.5, 3.0, -0.6), 0.71, 120.0),
            (3, Role::Striker, Behaviour::MoveToBall, Pose2::new(1.2, -0.4, 45f64.to_radians()), 0.64, 40.0),
            (4, Role::Midfielder, Behaviour::MoveToPoint, Pose2::new(-2.0, -3.8, 1.2), 0.15, 95.0),
            (5, Role::Striker, Behaviour::Stop, Pose2::new(4.5, 2.5, 3.0), 0.55, 1800.0),
        ];
        let opponents =
            [(1, 8.4, 0.0, 3.1), (2, 4.0, -2.0, 2.5), (3, 3.0, 1.5, -2.8), (4, 0.8, 3.6, -1.4), (5, 6.0, 4.0, 3.0)];
        let mut truth = GroundTruth { time: 12.5, ball, ball_velocity, ball_height: 0.0, robots: Vec::new() };
        for (id, role, behaviour, pose, battery, staleness_ms) in team {
            // The belief is a few centimetres off the truth, as it would be.
            let true_pose = Pose2::new(pose.position.x + 0.12, pose.position.y - 0.08, pose.heading + 0.1);
            truth.robots.push(TruthRobot { team: TeamColour::Cyan, id, pose: true_pose, velocity: Vec2::zero() });
            let relative = pose.to_robot(ball);
            let obstacles = opponents
                .iter()
                .map(|&(oid, x, y, _)| ObstacleRecord {
                    position: Point2::new(x - 0.05, y + 0.04),
                    id: 140 + u16::from(oid),
                    radius: 0.25,
                    seen: true,
                })
                .chain(team.iter().filter(|m| m.0 != id).map(|m| ObstacleRecord {
                    position: m.3.position,
                    id: u16::from(m.0),
                    radius: 0.25,
                    seen: true,
                }))
                .collect();
            let shared = SharedState {
                robot: RobotRecord {
                    id,
                    role,
                    behaviour,
                    team: TeamColour::Cyan,
                    goal: GoalColour::Yellow,
                    pose,
                    battery,
                    localization_quality: if id == 4 { 0.3 } else { 0.9 },
                    // Robot 4 covers an opponent for the coach, and its compass disagrees.
                    flags: RobotFlags {
                        running: true,
                        coached: id == 4,
                        heading_mismatch: id == 4,
                        ..Default::default()
                    },
                    ..Default::default()
                },
                ball: BallRecord { position: ball, relative, velocity: ball_velocity, visible: true, engaged: false },
                obstacles,
                agent_time: 12.4,
                cycle: 310,
                // A set piece in progress: robot 2 sees a free line, robot 4 an
                // occupied one while it covers opponent 2; robot 3 passes to 2.
                coordination: match id {
                    2 => Coordination { pass_line: PassLine::Free, ..Default::default() },
                    3 => Coordination { pass_to: Some(2), ..Default::default() },
                    4 => Coordination { pass_line: PassLine::Occupied, covering: Some(142), ..Default::default() },
                    _ => Coordination::default(),
                },
            };
            let tracks: Vec<(u16, Point2<Field>)> =
                opponents.iter().map(|&(oid, x, y, _)| (140 + u16::from(oid), Point2::new(x, y))).collect();
            let detail = Some(demo_detail(&view.league, id, true_pose, ball, &tracks));
            view.robots.insert(id, RobotEntry { shared, messages: 125, staleness_ms, latency_ms: 3.0, detail });
        }
        for (id, x, y, heading) in opponents {
            truth.robots.push(TruthRobot {
                team: TeamColour::Magenta,
                id,
                pose: Pose2::new(x, y, heading),
                velocity: Vec2::zero(),
            });
        }
        view.messages = view.robots.values().map(|r| r.messages).sum();
        view.details = view.messages;
        view.decode_errors = 2;
        view.referee = Some(RefereeSignal {
            phase: RefereePhase::Play,
            set_piece: SetPiece::KickOff,
            kicker: Some(TeamColour::Cyan),
            score_cyan: 1,
            score_magenta: 0,
            penalized: false,
        });
        view.truth = Some(truth);
        view.time = 12.5;
        view.source = "demo team".into();
        Self { view }
    }
}

impl ViewSource for DemoSource {
    fn snapshot(&mut self) -> StationView {
        self.view.clone()
    }
}

/// Checks the basestation drawn from `source`: every robot has a row, the
/// field view is there, and the picture matches `snapshot_name`. Takes any
/// source, so the embedded match can be checked the same way.
fn check_basestation(source: &mut dyn ViewSource, robots: &[u8], snapshot_name: &str) {
    let mut harness = basestation_harness(source, SIZE);
    for id in robots {
        harness.get_by_label(&format!("Robot {id}"));
    }
    harness.get_by_label(FIELD_VIEW_LABEL);
    // The layers sit in the field view's own menu.
    harness.get_by_label("Layers");
    harness.get_by_label("8 of 11 layers");
    let options = SnapshotOptions::new().threshold(SNAPSHOT_THRESHOLD).max_failed_pixels(SNAPSHOT_MAX_FAILED_PIXELS);
    harness.snapshot_options(snapshot_name, &options);
}

#[test]
fn basestation_shows_every_robot_and_matches_snapshot() {
    check_basestation(&mut DemoSource::new(), &[1, 2, 3, 4, 5], "basestation");
}

/// Every world-model layer on (line points, raw ball measurements, obstacle
/// limits with track ids, the airborne trajectory) for the whole team.
#[test]
fn world_model_layers_match_snapshot() {
    let mut source = DemoSource::new();
    let mut harness = basestation_harness(&mut source, SIZE);
    // The field view's layer menu offers each world-model layer.
    open_layers(&mut harness);
    for label in ["Line points", "Ball measurements", "Obstacle limits", "Airborne trajectory"] {
        harness.get_by_label(label);
    }
    harness.key_press(egui::Key::Escape);
    harness.state_mut().field_mut().layers = FieldLayers::all();
    harness.run_steps(2);
    let options = SnapshotOptions::new().threshold(SNAPSHOT_THRESHOLD).max_failed_pixels(SNAPSHOT_MAX_FAILED_PIXELS);
    harness.snapshot_options("world_model_layers", &options);
}

#[test]
fn world_model_layer_toggles_switch_their_layers() {
    let mut source = DemoSource::new();
    let mut harness = basestation_harness(&mut source, SIZE);
    assert!(!harness.state().field().layers.line_points);
    open_layers(&mut harness);
    harness.get_by_label("Line points").click();
    harness.run_steps(2);
    assert!(harness.state().field().layers.line_points);
    assert!(harness.state().field().layers.trajectory);
    harness.get_by_label("Airborne trajectory").click();
    harness.run_steps(2);
    assert!(!harness.state().field().layers.trajectory);
}

#[test]
fn layer_toggle_hides_the_ground_truth() {
    let mut source = DemoSource::new();
    let mut harness = basestation_harness(&mut source, SIZE);
    assert!(harness.state().field().layers.ground_truth);
    open_layers(&mut harness);
    harness.get_by_label("Ground truth").click();
    harness.run_steps(2);
    assert!(!harness.state().field().layers.ground_truth);
}

/// A source that keeps the operator's commands and referee calls.
struct Commanded {
    demo: DemoSource,
    commands: Vec<ControlCommand>,
    calls: Vec<RefereeCall>,
}

impl ViewSource for Commanded {
    fn snapshot(&mut self) -> StationView {
        self.demo.snapshot()
    }
    fn command(&mut self, command: ControlCommand) {
        self.commands.push(command);
    }
    fn referee(&mut self, call: RefereeCall) -> Result<(), String> {
        self.calls.push(call);
        Ok(())
    }
}

#[test]
fn a_referee_button_sends_its_call() {
    let mut source = Commanded { demo: DemoSource::new(), commands: Vec::new(), calls: Vec::new() };
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.get_by_label("Referee").click();
    harness.run_steps(2);
    harness.get_by_label("Dropped ball").click();
    harness.run_steps(2);
    drop(harness);
    assert_eq!(source.calls, [RefereeCall::both(Command::DROP_BALL)]);
}

/// In an SPL game the menu holds the GameController's buttons instead of the RefBox's.
#[test]
fn an_spl_station_shows_the_gamecontroller_buttons() {
    use touchline_agent::league::League;
    use touchline_app::referee::spl::SplCall;
    use touchline_net::referee::gamecontroller::{Penalty, State};
    let mut demo = DemoSource::new();
    demo.view.league = Arc::new(LeagueProfile { league: League::Spl, ..(*demo.view.league).clone() });
    let mut source = Commanded { demo, commands: Vec::new(), calls: Vec::new() };
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.get_by_label("Referee").click();
    harness.run_steps(2);
    for label in ["Initial", "Standby", "Ready", "Set", "Playing", "Finished", "First half", "Second half"] {
        harness.get_by_label(label);
    }
    assert!(harness.query_by_label("Dropped ball").is_none(), "an MSL call in an SPL game");
    harness.get_by_label("Playing").click();
    harness.run_steps(2);
    // A robot's penalty, two menus down.
    harness.get_by_label("Referee").click();
    harness.run_steps(2);
    harness.get_by_label("Magenta team").hover();
    harness.run_steps(2);
    harness.get_by_label("Penalty kick");
    harness.get_by_label("Magenta robot 2").hover();
    harness.run_steps(2);
    harness.get_by_label("Player pushing").click();
    harness.run_steps(2);
    drop(harness);
    assert_eq!(
        source.calls,
        [
            RefereeCall::spl(SplCall::State(State::PLAYING)),
            RefereeCall::spl(SplCall::Penalise {
                team: TeamColour::Magenta,
                robot: 2,
                penalty: Penalty::PLAYER_PUSHING
            }),
        ]
    );
}

#[test]
fn the_on_switch_and_team_buttons_send_their_commands() {
    let mut source = Commanded { demo: DemoSource::new(), commands: Vec::new(), calls: Vec::new() };
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.get_by_label("All OFF").click();
    harness.run_steps(2);
    // Robot 3 says it is on: its switch turns it off.
    harness.get_by_label("Robot 3 ON").click();
    harness.run_steps(2);
    harness.get_by_label("Blue").click();
    harness.run_steps(2);
    harness.get_by_label("Formation").click();
    harness.run_steps(2);
    harness.get_by_label("attacking 1-2").click();
    harness.run_steps(2);
    drop(harness);
    assert_eq!(
        source.commands,
        [
            ControlCommand::Running { robot: None, on: false },
            ControlCommand::Running { robot: Some(3), on: false },
            ControlCommand::Goal(GoalColour::Blue),
            ControlCommand::Formation(touchline_agent::play::formation::FormationName::new("attacking 1-2").unwrap()),
        ]
    );
}

#[test]
fn clicking_a_robot_row_inspects_it_and_shows_its_layers() {
    let mut source = DemoSource::new();
    let mut harness = basestation_harness(&mut source, SIZE);
    // The status corner names the source and the robots heard.
    harness.get_by_label("demo team");
    harness.get_by_label("robots 1 2 3 4 5");
    assert_eq!(harness.state().field().focus, None);
    harness.get_by_label("Robot 4").click();
    harness.run_steps(2);
    harness.get_by_label("Robot 4 inspector");
    harness.get_by_label("Heading sensor and localization disagree");
    harness.get_by_label("Battery low");
    assert_eq!(harness.state().field().focus, Some(4));
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("inspector.png");
    harness.render().unwrap().save(&out).unwrap();
    harness.get_by_label("Close").click();
    harness.run_steps(2);
    assert_eq!(harness.state().field().focus, None);
    assert!(harness.query_by_label("Robot 4 inspector").is_none());
}

#[test]
fn render_writes_a_png() {
    let out = std::env::temp_dir().join(format!("touchline-gui-test-{}.png", std::process::id()));
    render_basestation_png(&mut DemoSource::new(), SIZE, FieldLayers::all(), &out).unwrap();
    let bytes = std::fs::read(&out).unwrap();
    std::fs::remove_file(&out).ok();
    assert_eq!(&bytes[1..4], b"PNG");
}

/// The basestation of a live embedded match (simulator and agents on
/// threads, over the RTDB and loopback UDP): all five robots have a row and
/// are drawn on the field. A live match never looks the same twice, so its
/// picture is kept for people to look at rather than compared.
#[test]
fn embedded_match_shows_its_five_robots() {
    let setup = touchline_app::setup::Setup::load(None).unwrap();
    let mut source = touchline_app::runtime::embedded::EmbeddedMatch::start(&setup, 5).unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    while source.snapshot().robots.len() < 5 {
        assert!(std::time::Instant::now() < deadline, "the embedded team never showed up");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let mut harness = basestation_harness(&mut source, SIZE);
    for id in 1..=5 {
        harness.get_by_label(&format!("Robot {id}"));
    }
    let image = harness.render().unwrap();
    // Cyan robot discs on the green field: there must be plenty of them.
    let cyan = image.pixels().filter(|p| p.0[0] < 60 && p.0[1] > 150 && p.0[2] > 150).count();
    assert!(cyan > 500, "only {cyan} cyan pixels: are the robots drawn?");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("embedded_basestation.png");
    image.save(&out).unwrap();
    drop(harness);
}

#[test]
fn the_panels_menu_closes_and_reopens_a_tab_and_the_layout_menu_switches_the_theme() {
    let mut source = DemoSource::new();
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.get_by_label("All OFF");
    harness.get_by_label("Panels").click();
    harness.run_steps(2);
    // The menu's switch, not the tab of the same name.
    harness.get_by_role_and_label(egui::accesskit::Role::CheckBox, "Team control").click();
    harness.run_steps(2);
    assert!(!harness.state().workspace.is_open(Tab::TeamControl));
    harness.key_press(egui::Key::Escape);
    harness.run_steps(2);
    assert!(harness.query_by_label("All OFF").is_none());
    // The team table still shows.
    harness.get_by_label("Robot 3");
    harness.get_by_label("Layout").click();
    harness.run_steps(2);
    harness.get_by_label("Light").click();
    harness.run_steps(3);
    assert_eq!(harness.ctx.theme(), egui::Theme::Light);
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("light_theme.png");
    harness.render().unwrap().save(&out).unwrap();
    // The "Match" preset puts every panel back; the theme is a preference, not layout.
    harness.get_by_label("Match").click();
    harness.run_steps(3);
    assert!(harness.state().workspace.is_open(Tab::TeamControl));
    harness.get_by_label("All OFF");
    assert_eq!(harness.ctx.theme(), egui::Theme::Light);
}

/// Opens the first field view's layer menu.
fn open_layers(harness: &mut egui_kittest::Harness<'_, touchline_app::gui::Basestation>) {
    harness.get_by_label("Layers").click();
    harness.run_steps(2);
}
