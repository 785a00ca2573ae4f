//! Rendering one NAO camera frame (issue 23): 640 × 480 from the top camera
//! and 640 × 480 / 320 × 240 from the bottom one, on an SPL field with the
//! ball and four other robots in view, noise and shadows on, no blur; the
//! floor pass on `output.threads` threads (2), and once on one.
//!
//! Then the vision process on each of those frames (group `vision`), with
//! the automatic colour table made from the frame and the camera pose
//! known: the thesis' NAO took 137.8 ms a frame.
//!
//! `cargo bench -p touchline-sim --bench camera_image`

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use touchline_agent::frames::{Point2, Pose2, Robot};
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::projection::{CameraParams, Projector};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::vision::auto_colour_table::{AutoColourParams, auto_colour_table};
use touchline_agent::vision::vision_pipeline::{CameraView, Vision, VisionInput};
use touchline_agent::worldstate::TeamColour;
use touchline_sim::sensors::camera_image::{CameraImageParams, CameraRenderer, FrameRequest, half_size_projector};
use touchline_sim::sensors::camera_scene::OtherRobot;

fn bench(c: &mut Criterion) {
    let profile =
        LeagueProfile::from_toml(include_str!("../../../assets/leagues/spl.toml"), "spl.toml").expect("valid profile");
    let mut renderer = CameraRenderer::new(&profile, &CameraImageParams::builtin());
    let cameras = CameraParams::builtin();
    let top = Projector::new(&cameras.top);
    let bottom = Projector::new(&cameras.bottom);
    let bottom_half = half_size_projector(&cameras.bottom);
    let others = [
        OtherRobot { pose: Pose2::new(1.6, 0.6, 2.8), team: TeamColour::Magenta },
        OtherRobot { pose: Pose2::new(3.2, -1.2, 3.0), team: TeamColour::Magenta },
        OtherRobot { pose: Pose2::new(2.4, 1.8, -2.0), team: TeamColour::Cyan },
        OtherRobot { pose: Pose2::new(4.1, 0.2, 3.1), team: TeamColour::Magenta },
    ];
    let robot = Pose2::new(0.3, -0.4, 0.15);
    let ball = Some(renderer.ball_at(robot.to_field(Point2::<Robot>::new(0.9, 0.15))));
    let top_pose = CameraPose { height: 0.51, position: Point2::new(0.05, 0.0), roll: 0.0, pitch: 0.12, yaw: 0.0 };
    let bottom_pose = CameraPose { height: 0.47, position: Point2::new(0.05, 0.0), roll: 0.0, pitch: 0.75, yaw: 0.1 };
    let mut rng = SimRng::seeded(1);
    let mut frames = Vec::new();
    let mut group = c.benchmark_group("camera_image");
    for (name, projector, pose) in [
        ("top_640x480", &top, &top_pose),
        ("bottom_640x480", &bottom, &bottom_pose),
        ("bottom_320x240", &bottom_half, &bottom_pose),
    ] {
        let request = FrameRequest { robot, projector, pose, ball, others: &others, head_rate: [0.0; 2], time: 3.0 };
        let mut frame = renderer.render(&request, &mut rng);
        group.bench_function(name, |b| {
            b.iter(|| {
                renderer.render_into(black_box(&request), &mut rng, &mut frame);
                black_box(frame.image.yuyv()[0])
            })
        });
        frames.push((name, projector, *pose, frame));
    }
    // The same top frame on the caller's thread only.
    let mut single = CameraImageParams::builtin();
    single.output.threads = 1;
    let mut renderer = CameraRenderer::new(&profile, &single);
    let request =
        FrameRequest { robot, projector: &top, pose: &top_pose, ball, others: &others, head_rate: [0.0; 2], time: 3.0 };
    let mut frame = renderer.render(&request, &mut rng);
    group.bench_function("top_640x480_one_thread", |b| {
        b.iter(|| {
            renderer.render_into(black_box(&request), &mut rng, &mut frame);
            black_box(frame.image.yuyv()[0])
        })
    });
    group.finish();

    let mut group = c.benchmark_group("vision");
    let mut vision = Vision::new();
    for (name, projector, pose, frame) in &frames {
        let table = auto_colour_table(&frame.image, &AutoColourParams::builtin()).table;
        let input = VisionInput {
            image: &frame.image,
            table: &table,
            camera: if name.starts_with("top") { CameraId::Top } else { CameraId::Bottom },
            view: Some(CameraView { projector, pose }),
            capture_time: 3.0,
        };
        let seen = vision.process(input);
        assert!(!seen.frame.line_pixels.is_empty(), "{name}: the lines are in view");
        group.bench_function(*name, |b| b.iter(|| black_box(vision.process(black_box(input)).frame.line_pixels.len())));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
