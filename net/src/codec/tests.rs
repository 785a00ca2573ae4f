//! Samples of every kind for tests across the crate, and the helpers and
//! strategies the codec's tests share.

use super::frame::LENGTH_RANGE;
use super::*;
use proptest::prelude::*;
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::frames::{Point2, Point3, Pose2, Robot, Twist2, Vec2};
use touchline_agent::messages::{
    ActuatorCommand, BatteryReading, CursorApplied, FrontalBlob, KickerReading, RefereePhase, RefereeSignal,
    SensorFrame, SetPiece,
};
use touchline_agent::msl::odometry_pose::OdometryPose;
use touchline_agent::remote::cursor::{CursorCommand, CursorMotion, Strike};
use touchline_agent::remote::grabber::{ArmReading, GrabberCalibration, GrabberMode, GrabberReading};
use touchline_agent::remote::msl_telemetry::{CursorState, MAX_BATTERIES, MslTelemetry};
use touchline_agent::worldstate::{
    BallRecord, Behaviour, Coordination, FieldVelocity, GoalColour, ObstacleRecord, PassLine, RobotFlags, RobotRecord,
    Role, SharedState, TeamColour,
};

pub(super) const STAMP: u64 = 1_700_000_000_123_456;

/// A shared state with every field away from its default.
pub(crate) fn sample_shared_state() -> SharedState {
    SharedState {
        robot: RobotRecord {
            id: 3,
            role: Role::Striker,
            behaviour: Behaviour::Dribble,
            team: TeamColour::Magenta,
            goal: GoalColour::Blue,
            pose: Pose2::new(1.25, -2.5, 0.75),
            velocity: FieldVelocity { linear: Vec2::new(0.5, -0.25), angular: 1.5 },
            flags: RobotFlags { running: true, coached: true, lost: true, ..Default::default() },
            battery: 0.8,
            localization_quality: 0.95,
            formation: 2,
        },
        ball: BallRecord {
            position: Point2::new(3.1, 0.4),
            relative: Point2::new(1.9, 2.9),
            velocity: Vec2::new(-1.0, 0.1),
            visible: true,
            engaged: false,
        },
        obstacles: (0..5)
            .map(|i| ObstacleRecord {
                position: Point2::new(f64::from(i) * 0.7, -1.3),
                id: 1000 + i as u16,
                radius: 0.2 + f64::from(i) * 0.01,
                seen: i % 3 != 0,
            })
            .collect(),
        agent_time: 12_345.678_901,
        cycle: 424_242,
        coordination: Coordination { pass_line: PassLine::Occupied, pass_to: Some(4), covering: Some(1003) },
    }
}

pub(crate) fn sample_sensor_frame() -> SensorFrame {
    SensorFrame {
        robot: 2,
        team: TeamColour::Cyan,
        time: 98_765.432_1,
        line_points: (0..40).map(|i| Point2::new(f64::from(i) * 0.1, -f64::from(i) * 0.05)).collect(),
        obstacle_points: vec![Point2::new(1.0, 1.0), Point2::new(1.1, 0.9)],
        ball_candidates: vec![Point2::new(2.5, -0.3), Point2::new(-7.0, 9.0)],
        heading: -2.1,
        compass: -1.9,
        odometry: Twist2 { vx: 0.02, vy: -0.01, omega: 0.003 },
        battery: 0.66,
        ball_in_gap: true,
        fallen: true,
        referee: RefereeSignal {
            phase: RefereePhase::Prepare,
            set_piece: SetPiece::CornerKick,
            kicker: Some(TeamColour::Magenta),
            score_cyan: 2,
            score_magenta: 1,
            penalized: true,
        },
        frontal_blobs: vec![FrontalBlob { u: 320.5, v: 200.0, width: 42.0 }],
        depth_balls: vec![Point3::new(3.0, 0.5, 1.2), Point3::new(2.5, 0.4, 1.0)],
        batteries: sample_batteries(),
        kicker: KickerReading { volts: 361.5, ready: true },
        grabber: sample_grabber(),
        cursor_applied: Some(CursorApplied { stamp_unix_us: STAMP - 9_000, at_unix_us: STAMP - 2_500 }),
    }
}

fn sample_batteries() -> Vec<BatteryReading> {
    vec![BatteryReading { volts: 24.5, charge: 0.875 }, BatteryReading { volts: 12.25, charge: 0.5 }]
}

fn sample_grabber() -> GrabberReading {
    GrabberReading {
        mode: GrabberMode::Hold,
        arms: [ArmReading { raw: 700.0, low: 210.0, high: 742.0 }, ArmReading { raw: 3.0, low: 245.0, high: 701.0 }],
        barrier: true,
    }
}

pub(crate) fn sample_telemetry() -> MslTelemetry {
    MslTelemetry {
        robot: 2,
        time: 123.456,
        batteries: sample_batteries(),
        compass: -1.5,
        imu_yaw: 2.25,
        odometry: OdometryPose { x: 1.5, y: -0.25, theta: 7.0 },
        velocity: Twist2 { vx: 0.5, vy: -0.125, omega: 0.25 },
        kicker: KickerReading { volts: 120.0, ready: true },
        grabber: sample_grabber(),
        cursor: CursorState {
            active: true,
            deadman: true,
            request: 9,
            commands: 1234,
            commanded: Twist2 { vx: 0.75, vy: 0.25, omega: -1.0 },
            applied: Some(CursorApplied { stamp_unix_us: STAMP, at_unix_us: STAMP + 1_234 }),
        },
    }
}

pub(crate) fn sample_actuator_command() -> ActuatorCommand {
    ActuatorCommand {
        robot: 2,
        frame_time: 98_765.432_1,
        velocity: Twist2 { vx: 1.5, vy: -0.5, omega: 2.0 },
        kick_speed: 6.5,
        dribbler: true,
        kick_elevation: 0.4,
        kick_power: 35.0,
        localization_heading: Some(1.25),
        grabber: Some(GrabberMode::Release),
        grabber_calibrate: Some(GrabberCalibration::Low),
        cursor_stamp_unix_us: STAMP,
        halt: true,
    }
}

/// Equal within the f32 the value travelled as.
pub(super) fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= f64::from(f32::EPSILON) * a.abs().max(1.0)
}
pub(super) fn close_pt<F: touchline_agent::frames::Frame>(a: Point2<F>, b: Point2<F>) -> bool {
    close(a.x, b.x) && close(a.y, b.y)
}
pub(super) fn close_twist(a: Twist2, b: Twist2) -> bool {
    close(a.vx, b.vx) && close(a.vy, b.vy) && close(a.omega, b.omega)
}

pub(super) fn assert_shared_close(got: &SharedState, want: &SharedState) {
    let (g, w) = (&got.robot, &want.robot);
    assert_eq!(
        (g.id, g.role, g.behaviour, g.team, g.goal, g.flags),
        (w.id, w.role, w.behaviour, w.team, w.goal, w.flags)
    );
    assert!(close_pt(g.pose.position, w.pose.position) && close(g.pose.heading, w.pose.heading), "{g:?} vs {w:?}");
    assert!(close(g.velocity.linear.x, w.velocity.linear.x) && close(g.velocity.linear.y, w.velocity.linear.y));
    assert!(close(g.velocity.angular, w.velocity.angular));
    assert_eq!((g.battery, g.localization_quality), (w.battery, w.localization_quality));
    assert_eq!(g.formation, w.formation);
    let (gb, wb) = (&got.ball, &want.ball);
    assert!(close_pt(gb.position, wb.position) && close_pt(gb.relative, wb.relative));
    assert!(close(gb.velocity.x, wb.velocity.x) && close(gb.velocity.y, wb.velocity.y));
    assert_eq!((gb.visible, gb.engaged), (wb.visible, wb.engaged));
    // Times are f64 on the wire, so they come back exactly.
    assert_eq!((got.agent_time, got.cycle), (want.agent_time, want.cycle));
    assert_eq!(got.obstacles.len(), want.obstacles.len());
    for (g, w) in got.obstacles.iter().zip(&want.obstacles) {
        assert_eq!((g.id, g.seen), (w.id, w.seen));
        assert!(close_pt(g.position, w.position) && close(g.radius, w.radius));
    }
}

fn assert_points_close(got: &[Point2<Robot>], want: &[Point2<Robot>]) {
    assert_eq!(got.len(), want.len());
    assert!(got.iter().zip(want).all(|(g, w)| close_pt(*g, *w)), "{got:?} vs {want:?}");
}

pub(super) fn assert_sensor_close(got: &SensorFrame, want: &SensorFrame) {
    assert_eq!((got.robot, got.team, got.time), (want.robot, want.team, want.time));
    assert_points_close(&got.line_points, &want.line_points);
    assert_points_close(&got.obstacle_points, &want.obstacle_points);
    assert_points_close(&got.ball_candidates, &want.ball_candidates);
    assert!(close(got.heading, want.heading) && close_twist(got.odometry, want.odometry));
    assert!(close(got.compass, want.compass));
    assert_eq!(got.frontal_blobs, want.frontal_blobs);
    assert_eq!(got.depth_balls.len(), want.depth_balls.len());
    for (g, w) in got.depth_balls.iter().zip(&want.depth_balls) {
        assert!(close(g.x, w.x) && close(g.y, w.y) && close(g.z, w.z));
    }
    assert_eq!((got.battery, got.ball_in_gap, got.referee), (want.battery, want.ball_in_gap, want.referee));
    assert_eq!(got.batteries, want.batteries.iter().copied().take(MAX_BATTERIES).collect::<Vec<_>>());
    assert_eq!((got.kicker, got.grabber, got.cursor_applied), (want.kicker, want.grabber, want.cursor_applied));
}

pub(crate) fn sample_detail() -> WorldModelDetail {
    WorldModelDetail {
        robot: 4,
        agent_time: 321.5,
        line_points: (0..100).map(|i| Point2::new(f64::from(i) * 0.05, 1.0)).collect(),
        ball_measurements: vec![Point2::new(2.0, 0.5)],
        obstacles: vec![ObstacleOutline { left: Point2::new(1.0, 1.2), right: Point2::new(1.1, 0.8), id: 4321 }],
        trajectory: (0..40).map(|i| Point3::new(f64::from(i) * 0.1, 0.0, 0.5)).collect(),
        crossing: Some(Point2::new(-9.0, 0.4)),
    }
}

/// Rewrites the payload-length field to match the current length.
pub(super) fn fix_length(bytes: &mut [u8]) {
    let len = u16::try_from(bytes.len() - HEADER_LEN).unwrap();
    bytes[LENGTH_RANGE].copy_from_slice(&len.to_le_bytes());
}

pub(crate) fn sample_cursor() -> CursorRequest {
    CursorRequest {
        robot: 3,
        command: CursorCommand {
            motion: CursorMotion::Wheels { vx: 1.25, vy: -0.5, omega: 2.0 },
            strike: Some(Strike::Pass { power: 0.75 }),
            slot: None,
            request: 77,
        },
        grabber: GrabberMode::Hold,
        calibrate: Some(GrabberCalibration::High),
    }
}

fn arb_f64() -> impl Strategy<Value = f64> {
    -1000.0f64..1000.0
}
fn arb_point<F: touchline_agent::frames::Frame>() -> impl Strategy<Value = Point2<F>> {
    (arb_f64(), arb_f64()).prop_map(|(x, y)| Point2::new(x, y))
}
fn arb_team() -> impl Strategy<Value = TeamColour> {
    prop_oneof![Just(TeamColour::Cyan), Just(TeamColour::Magenta)]
}

pub(super) fn arb_shared_state() -> impl Strategy<Value = SharedState> {
    (
        any::<u8>(),
        0..Role::ALL.len(),
        0..Behaviour::ALL.len(),
        arb_team(),
        (arb_f64(), arb_f64(), -3.0f64..3.0),
        any::<[bool; 8]>(),
        (arb_point(), arb_point()),
        proptest::collection::vec((arb_point(), any::<u16>()), 0..MAX_SHARED_OBSTACLES),
        (0.0f64..1e7, any::<u32>()),
    )
        .prop_map(|(id, role, behaviour, team, (x, y, h), flags, (ball, rel), obstacles, (t, cycle))| {
            let mut s = SharedState::default();
            s.robot.id = id;
            s.robot.formation = cycle as u8;
            s.robot.role = Role::ALL[role];
            s.robot.behaviour = Behaviour::ALL[behaviour];
            s.robot.team = team;
            s.robot.goal = if flags[4] { GoalColour::Blue } else { GoalColour::Yellow };
            s.robot.pose = Pose2::new(x, y, h);
            s.robot.flags = RobotFlags {
                running: flags[0],
                role_forced: flags[1],
                coached: flags[2],
                fallen: flags[5],
                lost: flags[6],
                heading_mismatch: flags[7],
            };
            s.ball.position = ball;
            s.ball.relative = rel;
            s.ball.visible = flags[3];
            s.obstacles = obstacles
                .into_iter()
                .map(|(position, id)| ObstacleRecord { position, id, radius: 0.25, seen: id % 2 == 0 })
                .collect();
            s.agent_time = t;
            s.cycle = cycle;
            s
        })
}

pub(super) fn arb_sensor_frame() -> impl Strategy<Value = SensorFrame> {
    (
        any::<u8>(),
        arb_team(),
        0.0f64..1e7,
        proptest::collection::vec(arb_point(), 0..MAX_LINE_POINTS),
        proptest::collection::vec(arb_point(), 0..MAX_OBSTACLE_POINTS),
        proptest::collection::vec(arb_point(), 0..MAX_BALL_CANDIDATES),
        any::<bool>(),
    )
        .prop_map(|(robot, team, time, line_points, obstacle_points, ball_candidates, ball_in_gap)| SensorFrame {
            robot,
            team,
            time,
            line_points,
            obstacle_points,
            ball_candidates,
            ball_in_gap,
            ..Default::default()
        })
}

/// A valid datagram of any kind.
pub(super) fn arb_datagram() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        arb_shared_state().prop_map(|s| encode_shared_state(&s, STAMP)),
        arb_sensor_frame().prop_map(|f| encode_sensor_frame(&f, STAMP)),
        (arb_f64(), any::<bool>()).prop_map(|(v, dribbler)| encode_actuator_command(
            &ActuatorCommand { velocity: Twist2 { vx: v, vy: -v, omega: v }, dribbler, ..Default::default() },
            STAMP
        )),
        arb_detail().prop_map(|d| encode_detail(&d, STAMP)),
        arb_relay().prop_map(|r| encode_referee(&r, STAMP)),
        (arb_f64(), any::<u32>()).prop_map(|(v, commands)| {
            let mut t = sample_telemetry();
            t.odometry.x = v;
            t.cursor.commands = commands;
            encode_msl_telemetry(&t, STAMP)
        }),
        Just(encode_joints(&humanoid::tests::sample_joints(), STAMP)),
        Just(encode_slot_play(&humanoid::tests::kick_request(), STAMP)),
        Just(encode_humanoid_telemetry(&humanoid::tests::sample_telemetry(), STAMP)),
        (arb_f64(), any::<u32>(), any::<bool>()).prop_map(|(v, request, walk)| {
            let mut c = sample_cursor();
            c.command.request = request;
            c.command.motion = if walk {
                CursorMotion::Walk { x: v, y: -v, theta: v, step_hz: 1.0 }
            } else {
                CursorMotion::Wheels { vx: v, vy: -v, omega: v }
            };
            encode_cursor(&c, STAMP).unwrap()
        }),
    ]
}

pub(super) fn arb_relay() -> impl Strategy<Value = RefereeRelay> {
    (
        any::<u8>(),
        prop::sample::select(vec![RefereePhase::Stop, RefereePhase::Prepare, RefereePhase::Play]),
        prop::sample::select(SetPiece::ALL.to_vec()),
        proptest::option::of(prop::sample::select(vec![TeamColour::Cyan, TeamColour::Magenta])),
        any::<u8>(),
        any::<u8>(),
        any::<bool>(),
    )
        .prop_map(|(robot, phase, set_piece, kicker, score_cyan, score_magenta, penalized)| RefereeRelay {
            robot,
            signal: RefereeSignal { phase, set_piece, kicker, score_cyan, score_magenta, penalized },
        })
}

fn arb_detail() -> impl Strategy<Value = WorldModelDetail> {
    (
        proptest::collection::vec(arb_point(), 0..2 * MAX_DETAIL_LINE_POINTS),
        proptest::collection::vec((arb_point(), arb_point(), any::<u16>()), 0..MAX_DETAIL_OBSTACLES),
        proptest::collection::vec((arb_f64(), arb_f64(), arb_f64()), 0..MAX_DETAIL_TRAJECTORY),
        proptest::option::of(arb_point()),
    )
        .prop_map(|(line_points, outlines, samples, crossing)| WorldModelDetail {
            robot: 3,
            agent_time: 42.0,
            line_points,
            ball_measurements: Vec::new(),
            obstacles: outlines.into_iter().map(|(left, right, id)| ObstacleOutline { left, right, id }).collect(),
            trajectory: samples.into_iter().map(|(x, y, z)| Point3::new(x, y, z)).collect(),
            crossing,
        })
}
