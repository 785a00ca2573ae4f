//! The world model's stages one at a time, on inputs recorded from a
//! simulated MSL match: the ball filter (thesis §4.2, Algorithm 4), obstacle
//! building (§4.3.1, Algorithm 5) and the whole obstacle stage with tracking
//! (§4.3), the sonar avoidance (§4.6.2, Algorithm 6), mov2d (§4.6.1,
//! Algorithms 7–8) and pixel-to-ground projection (§5.2.1).
//!
//! `cargo bench -p touchline-agent --bench world_model`

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::{Duration, Instant};
use touchline_agent::ball::ball_filter::{BallFilter, BallFilterInput};
use touchline_agent::frames::{Point2, Vec2};
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::projection::{CameraParams, Pixel, Projector};
use touchline_agent::motion::mov2d::{Mov2dInput, Mov2dLimits, mov2d_command};
use touchline_agent::motion::sonar::{ObstacleReading, SonarAvoidance};
use touchline_agent::msl::perception::{Percepts, perceive};
use touchline_agent::msl::proprioception::proprioception;
use touchline_agent::obstacles::obstacle_builder::{ObstacleBuilderInput, build_obstacles};
use touchline_agent::obstacles::{ObstacleStage, ObstacleStageInput};
use touchline_agent::worldstate::{GoalColour, TeamMate};
use touchline_sim::scenarios::sonar_lab::SonarLabConfig;

struct Recorded {
    steps: Vec<common::Step>,
    percepts: Vec<Percepts>,
    in_gap: Vec<bool>,
}

fn recorded() -> Recorded {
    let params = common::agent_params();
    let steps = common::record(2, 40.0, 1);
    let percepts = steps.iter().map(|s| perceive(&s.frame, &params.perception)).collect();
    let in_gap = steps.iter().map(|s| proprioception(&s.frame, GoalColour::Yellow).ball_in_gap).collect();
    Recorded { steps, percepts, in_gap }
}

/// Times `step(state, i)` over the recording in order, a fresh `state` from
/// `make` at each pass, `iters` steps in all.
fn replay<S>(iters: u64, n: usize, make: impl Fn() -> S, mut step: impl FnMut(&mut S, usize)) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut state = make();
        for i in 0..n {
            if done == iters {
                break;
            }
            let t = Instant::now();
            step(&mut state, i);
            total += t.elapsed();
            done += 1;
        }
    }
    total
}

fn bench(c: &mut Criterion) {
    let profile = common::profile();
    let params = common::agent_params();
    let r = recorded();
    let n = r.steps.len();
    let mut g = c.benchmark_group("world_model");

    g.bench_function("ball_filter", |b| {
        b.iter_custom(|iters| {
            replay(
                iters,
                n,
                || BallFilter::new(params.ball.clone(), &profile),
                |f, i| {
                    black_box(f.cycle(BallFilterInput {
                        time: r.steps[i].frame.time,
                        pose: r.steps[i].pose,
                        candidates: &r.percepts[i].ball_candidates,
                        in_gap: r.in_gap[i],
                    }));
                },
            )
        })
    });

    g.bench_function("obstacle_builder", |b| {
        b.iter_custom(|iters| {
            replay(
                iters,
                n,
                || (),
                |(), i| {
                    let input = ObstacleBuilderInput {
                        pose: r.steps[i].pose,
                        points: &r.percepts[i].obstacle_points,
                        profile: &profile,
                    };
                    black_box(build_obstacles(input, &params.obstacles.builder));
                },
            )
        })
    });

    let mates: Vec<Vec<&TeamMate>> =
        r.steps.iter().map(|s| s.mates.iter().filter(|m| m.shared.robot.id != 2).collect()).collect();
    g.bench_function("obstacle_stage_with_tracking", |b| {
        b.iter_custom(|iters| {
            replay(
                iters,
                n,
                || ObstacleStage::new(params.obstacles.clone()),
                |stage, i| {
                    black_box(stage.cycle(ObstacleStageInput {
                        time: r.steps[i].frame.time,
                        pose: r.steps[i].pose,
                        points: &r.percepts[i].obstacle_points,
                        me: 2,
                        mates: &mates[i],
                        profile: &profile,
                    }));
                },
            )
        })
    });

    let lab = SonarLabConfig::from_toml_str(include_str!("../../../assets/sonar/lab.toml"), "lab.toml").unwrap();
    let readings: Vec<Vec<ObstacleReading>> = r
        .percepts
        .iter()
        .map(|p| p.obstacle_points.iter().map(|&q| ObstacleReading::from_point(q)).collect())
        .collect();
    // Towards the ball, as a dribbling robot's target.
    let targets: Vec<f64> = r
        .percepts
        .iter()
        .map(|p| p.ball_candidates.first().map_or(0.0, |b| b.coords().y.atan2(b.coords().x)))
        .collect();
    g.bench_function("sonar", |b| {
        b.iter_custom(|iters| {
            replay(
                iters,
                n,
                || SonarAvoidance::new(lab.sonar.clone(), profile.robot.radius).unwrap(),
                |s, i| {
                    let _ = black_box(s.step(&readings[i], targets[i]));
                },
            )
        })
    });

    // From each recorded pose and its velocity towards the ball.
    let limits = Mov2dLimits::new(profile.robot.max_speed, profile.robot.max_acceleration);
    let mov2d_inputs: Vec<Mov2dInput> = (1..n)
        .map(|i| {
            let (a, p) = (&r.steps[i - 1], &r.steps[i]);
            let dt = (p.frame.time - a.frame.time).max(1e-3);
            let v = (p.pose.position - a.pose.position) * (1.0 / dt);
            let target = r.percepts[i].ball_candidates.first().map_or(Point2::new(0.0, 0.0), |b| p.pose.to_field(*b));
            let speed = v.norm().min(limits.max_speed);
            let velocity = if v.norm() > 0.0 { v * (speed / v.norm()) } else { v };
            Mov2dInput { position: p.pose.position, velocity, target, final_velocity: Vec2::new(0.0, 0.0) }
        })
        .collect();
    g.bench_function("mov2d", |b| {
        b.iter_custom(|iters| {
            replay(
                iters,
                mov2d_inputs.len(),
                || (),
                |(), i| {
                    let _ = black_box(mov2d_command(&params.mov2d, &mov2d_inputs[i], &limits));
                },
            )
        })
    });

    // A NAO's top camera looking ahead, every 16th pixel of its image.
    let cameras = CameraParams::builtin();
    let projector = Projector::new(&cameras.top);
    let pose = CameraPose { height: 0.52, position: Point2::new(0.06, 0.0), roll: 0.0, pitch: 0.15, yaw: 0.0 };
    let [w, h] = projector.image_size();
    let pixels: Vec<Pixel> = (0..h)
        .step_by(16)
        .flat_map(|y| (0..w).step_by(16).map(move |x| Pixel { u: f64::from(x), v: f64::from(y) }))
        .collect();
    g.bench_function("projection_pixel_to_ground", |b| {
        b.iter_custom(|iters| {
            replay(
                iters,
                pixels.len(),
                || (),
                |(), i| {
                    let _ = black_box(projector.pixel_to_ground(pixels[i], &pose));
                },
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
