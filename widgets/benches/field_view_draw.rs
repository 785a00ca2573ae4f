//! CPU time to draw one frame of the field view with every layer on, 10
//! robots and 1,500 line points (issue 5's figure; target ≤ 4 ms): egui's
//! pass over a 1280×800 central panel holding the view, then tessellation
//! into triangles, as eframe does before it hands a frame to the GPU. No GPU.
//!
//! Two measures of the same frame: wall time, and the thread's CPU time
//! (Linux), which is the figure and holds on a loaded machine.
//! `cargo bench -p touchline-widgets --bench field_view_draw`; criterion
//! keeps its estimates in target/criterion/.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::frames::{Field, Point2, Point3, Pose2, Robot, Vec2};
use touchline_agent::league::{LeagueProfile, LineFeature};
use touchline_agent::truth::{GroundTruth, TruthRobot};
use touchline_agent::worldstate::{
    BallRecord, Coordination, FIRST_NON_TEAMMATE_ID, ObstacleRecord, PassLine, RobotRecord, Role, SharedState,
    TeamColour,
};
use touchline_widgets::{FieldLayers, FieldScene, FieldView, FieldViewState, SceneRobot};

/// The figure's load: robots drawn with their per-stage layers, and the
/// line points they used, in all.
const ROBOTS: usize = 10;
const LINE_POINTS: usize = 1500;
/// Opponents each robot tracks (obstacles, their outlines, ground truth).
const OPPONENTS: usize = 5;
/// The basestation's window, points.
const WINDOW: egui::Vec2 = egui::vec2(1280.0, 800.0);
/// Spacing of the candidate line points along the markings, m.
const MARKING_STEP: f64 = 0.05;

fn msl() -> LeagueProfile {
    LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").expect("the MSL profile")
}

/// Points every `step` metres along all the field markings.
fn markings(league: &LeagueProfile, step: f64) -> Vec<Point2<Field>> {
    let mut out = Vec::new();
    for feature in league.line_features() {
        match feature {
            LineFeature::Segment { a, b } => {
                let n = (a.distance(b) / step).ceil().max(1.0) as usize;
                out.extend((0..=n).map(|i| a.lerp(b, i as f64 / n as f64)));
            }
            LineFeature::Arc { centre, radius, start, sweep } => {
                let n = ((radius * sweep.abs()) / step).ceil().max(1.0) as usize;
                out.extend((0..=n).map(|i| centre + Vec2::from_angle(start + sweep * i as f64 / n as f64) * radius));
            }
        }
    }
    out
}

/// Everything one frame draws, owned; [`Team::scene`] borrows it as the widget's input.
struct Team {
    league: LeagueProfile,
    states: Vec<SharedState>,
    details: Vec<WorldModelDetail>,
    truth: GroundTruth,
}

impl Team {
    /// Ten robots spread over the field in two rows, five opponents between
    /// them, the ball in play; every coordination layer has something to draw.
    fn new() -> Self {
        let league = msl();
        let (hl, hw) = (league.half_length(), league.half_width());
        let ball = Point2::<Field>::new(1.5, -0.8);
        let opponents: Vec<Point2<Field>> = (0..OPPONENTS)
            .map(|j| Point2::new(-hl * 0.6 + j as f64 * hl * 0.3, hw * (0.15 - 0.1 * j as f64)))
            .collect();
        let poses: Vec<Pose2> = (0..ROBOTS)
            .map(|i| {
                let row = if i % 2 == 0 { -0.5 } else { 0.5 };
                Pose2::new(-hl * 0.85 + i as f64 * hl * 0.18, hw * row, i as f64 * 0.6)
            })
            .collect();
        let lines = markings(&league, MARKING_STEP);
        let per_robot = LINE_POINTS / ROBOTS;
        let mut states = Vec::new();
        let mut details = Vec::new();
        for (i, &pose) in poses.iter().enumerate() {
            let id = u8::try_from(i + 1).expect("few robots");
            // The markings nearest the robot, as its camera would see them.
            let mut near = lines.clone();
            near.sort_by(|a, b| a.distance(pose.position).total_cmp(&b.distance(pose.position)));
            let line_points: Vec<Point2<Robot>> = near.iter().take(per_robot).map(|&p| pose.to_robot(p)).collect();
            let mut obstacles: Vec<ObstacleRecord> = opponents
                .iter()
                .enumerate()
                .map(|(j, &at)| ObstacleRecord {
                    position: at,
                    id: FIRST_NON_TEAMMATE_ID + j as u16,
                    radius: league.robot.radius,
                    seen: j % 2 == 0,
                })
                .collect();
            // Two team mates it sees too.
            for mate in [(i + 1) % ROBOTS, (i + 2) % ROBOTS] {
                obstacles.push(ObstacleRecord {
                    position: poses[mate].position,
                    id: mate as u16 + 1,
                    radius: league.robot.radius,
                    seen: true,
                });
            }
            let outlines = opponents
                .iter()
                .enumerate()
                .map(|(j, &at)| {
                    let side = (at - pose.position).normalized().perp() * league.robot.radius;
                    ObstacleOutline { left: at + side, right: at - side, id: FIRST_NON_TEAMMATE_ID + j as u16 }
                })
                .collect();
            let coordination = match i % 4 {
                0 => Coordination { pass_line: PassLine::Free, ..Default::default() },
                1 => Coordination { pass_line: PassLine::Occupied, ..Default::default() },
                2 => Coordination { pass_to: Some(id % ROBOTS as u8 + 1), ..Default::default() },
                _ => Coordination {
                    covering: Some(FIRST_NON_TEAMMATE_ID + (i % OPPONENTS) as u16),
                    ..Default::default()
                },
            };
            let (trajectory, crossing) = if i == 0 {
                // The goalkeeper follows a lob: eleven samples and where it crosses the goal line.
                let samples = (0..=10)
                    .map(|k| f64::from(k) * 0.1)
                    .map(|t| Point3::new(-3.0 - 6.0 * t, 1.5 - 1.44 * t, 0.2 + 5.0 * t - 4.9 * t * t))
                    .collect();
                (samples, Some(Point2::new(-hl, 0.06)))
            } else {
                (Vec::new(), None)
            };
            let measured = [Point2::new(ball.x + 0.05, ball.y - 0.03), Point2::new(ball.x - 0.04, ball.y + 0.02)];
            details.push(WorldModelDetail {
                robot: id,
                agent_time: 10.0,
                line_points,
                ball_measurements: measured.iter().map(|&m| pose.to_robot(m)).collect(),
                obstacles: outlines,
                trajectory,
                crossing,
            });
            states.push(SharedState {
                robot: RobotRecord {
                    id,
                    role: [Role::Goalie, Role::Striker, Role::Midfielder, Role::Receiver, Role::Replacer][i % 5],
                    team: TeamColour::Cyan,
                    pose,
                    ..Default::default()
                },
                ball: BallRecord {
                    position: ball,
                    relative: pose.to_robot(ball),
                    velocity: Vec2::new(1.2, 0.4),
                    visible: true,
                    engaged: false,
                },
                obstacles,
                agent_time: 10.0,
                cycle: 300,
                coordination,
            });
        }
        let mut robots: Vec<TruthRobot> = poses
            .iter()
            .enumerate()
            .map(|(i, &p)| TruthRobot {
                team: TeamColour::Cyan,
                id: i as u8 + 1,
                pose: Pose2::new(p.position.x + 0.1, p.position.y - 0.05, p.heading + 0.05),
                velocity: Vec2::default(),
            })
            .collect();
        robots.extend(opponents.iter().enumerate().map(|(j, &at)| TruthRobot {
            team: TeamColour::Magenta,
            id: j as u8 + 1,
            pose: Pose2::new(at.x, at.y, std::f64::consts::PI),
            velocity: Vec2::default(),
        }));
        let truth = GroundTruth {
            time: 10.0,
            robots,
            ball: Point2::new(ball.x + 0.08, ball.y),
            ball_velocity: Vec2::new(1.2, 0.4),
            ball_height: 0.0,
        };
        Self { league, states, details, truth }
    }

    fn scene(&self) -> FieldScene<'_> {
        let robots = self
            .states
            .iter()
            .zip(&self.details)
            .map(|(state, detail)| SceneRobot { state, stale: false, detail: Some(detail) })
            .collect();
        FieldScene { league: &self.league, robots, truth: Some(&self.truth), focus: None }
    }
}

/// One frame: the widget drawn into a central panel, then tessellated.
fn frame(ctx: &egui::Context, scene: &FieldScene<'_>, view: &mut FieldViewState) -> Vec<egui::ClippedPrimitive> {
    let input =
        egui::RawInput { screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, WINDOW)), ..Default::default() };
    let mut output = ctx.run_ui(input, |ui| {
        egui::CentralPanel::default_margins().show(ui, |ui| {
            FieldView::new(scene, FieldLayers::all()).show(ui, view);
        });
    });
    // The font texture goes to no GPU here.
    output.textures_delta.clear();
    ctx.tessellate(output.shapes, output.pixels_per_point)
}

fn field_view_draw(c: &mut Criterion) {
    let team = Team::new();
    let scene = team.scene();
    assert_eq!(scene.detailed().map(|(_, d)| d.line_points.len()).sum::<usize>(), LINE_POINTS);
    let ctx = egui::Context::default();
    let mut view = FieldViewState::default();
    // The first frames load the fonts and lay out the glyphs once.
    for _ in 0..3 {
        frame(&ctx, &scene, &mut view);
    }
    c.bench_function("field_view_draw/all_layers_10_robots_1500_line_points", |b| {
        b.iter(|| black_box(frame(&ctx, &scene, &mut view)))
    });
    // The figure is CPU time: on a shared machine wall time also counts the
    // time other processes hold the core.
    c.bench_function("field_view_draw/cpu_time/all_layers_10_robots_1500_line_points", |b| {
        b.iter_custom(|iters| {
            let start = thread_cpu_ns();
            for _ in 0..iters {
                black_box(frame(&ctx, &scene, &mut view));
            }
            Duration::from_nanos(thread_cpu_ns().saturating_sub(start))
        })
    });
}

/// CPU time this thread has run, ns: the first field of Linux's
/// /proc/thread-self/schedstat (the scheduler's exact run time).
fn thread_cpu_ns() -> u64 {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").expect("Linux's /proc/thread-self/schedstat");
    text.split_whitespace().next().and_then(|t| t.parse().ok()).expect("a run time in ns")
}

criterion_group!(benches, field_view_draw);
criterion_main!(benches);
