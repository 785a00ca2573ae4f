//! The renderer's tests: rays, colours, objects, noise, blur and light.

use super::*;
use touchline_agent::frames::Robot;
use touchline_agent::humanoid::projection::CameraParams;
use touchline_agent::worldstate::TeamColour;

fn pose(height: f64, roll: f64, pitch: f64, yaw: f64) -> CameraPose {
    CameraPose { height, position: Point2::new(0.05, 0.0), roll, pitch, yaw }
}

fn quiet() -> CameraImageParams {
    let mut p = CameraImageParams::builtin();
    p.noise.y_sigma = 0.0;
    p.noise.chroma_sigma = 0.0;
    p
}

struct Setup {
    renderer: CameraRenderer,
    projector: Projector,
}

fn setup(params: &CameraImageParams) -> Setup {
    Setup {
        renderer: CameraRenderer::new(&crate::fixtures::spl(), params),
        projector: Projector::new(&CameraParams::builtin().top),
    }
}

fn request<'a>(
    projector: &'a Projector,
    robot: Pose2,
    pose: &'a CameraPose,
    ball: Option<Point3<Field>>,
    others: &'a [OtherRobot],
) -> FrameRequest<'a> {
    FrameRequest { robot, projector, pose, ball, others, head_rate: [0.0, 0.0], time: 0.0 }
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

#[test]
fn each_pixel_ray_meets_the_ground_where_the_projector_says() {
    let s = setup(&quiet());
    let robots = [Pose2::new(0.0, 0.0, 0.0), Pose2::new(-2.0, 1.0, 2.5), Pose2::new(3.0, -2.0, -1.0)];
    let poses =
        [pose(0.5, 0.0, 0.3, 0.0), pose(0.48, 0.05, 0.45, 0.6), pose(0.45, -0.12, 0.8, -1.9), pose(0.5, 0.3, 0.2, 3.0)];
    let mut checked = 0;
    for robot in robots {
        for p in &poses {
            let cam = s.renderer.camera(&request(&s.projector, robot, p, None, &[]));
            for v in (0..480).step_by(23) {
                for u in (0..640).step_by(29) {
                    let d = cam.ray(u, v);
                    let truth = s.projector.pixel_to_ground(Pixel::new(u as f64 + 0.5, v as f64 + 0.5), p);
                    if d[2] >= 0.0 {
                        assert!(truth.is_err(), "({u}, {v}) looks up but projects to {truth:?}");
                        continue;
                    }
                    let t = cam.origin[2] / -d[2];
                    let field = Point2::<Field>::new(cam.origin[0] + t * d[0], cam.origin[1] + t * d[1]);
                    let g = robot.to_robot(field);
                    let expected = truth.unwrap();
                    if expected.coords().norm() > 30.0 {
                        continue; // near the horizon both lose digits
                    }
                    assert!(g.distance(expected) < 1e-6, "({u}, {v}) {p:?}: {g:?} vs {expected:?}");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn intrinsics_are_read_back_exactly_and_the_half_size_camera_sees_the_same_rays() {
    let config = CameraParams::builtin().top;
    let (f, cu, cv) = intrinsics(&Projector::new(&config));
    let i = &config.intrinsics;
    assert!((f - i.focal_length / i.pixel_size).abs() < 1e-9 && cu == i.ccd_centre[0] && cv == i.ccd_centre[1]);
    let half = half_size_projector(&config);
    assert_eq!(half.image_size(), [320, 240]);
    let full = Projector::new(&config);
    let p = pose(0.5, 0.02, 0.4, 0.1);
    for (u, v) in [(10.0, 300.0), (320.0, 470.0), (600.0, 200.0)] {
        let a = full.pixel_to_ground(Pixel::new(u, v), &p).unwrap();
        let b = half.pixel_to_ground(Pixel::new(u / 2.0, v / 2.0), &p).unwrap();
        assert!(a.distance(b) < 1e-9, "{a:?} {b:?}");
    }
}

#[test]
fn lines_are_bright_and_unsaturated_and_grass_is_green() {
    let mut s = setup(&CameraImageParams::builtin());
    // Near the centre circle, looking down at the halfway line.
    let p = pose(0.5, 0.0, 0.45, 0.0);
    let f =
        s.renderer.render(&request(&s.projector, Pose2::new(-1.0, 0.3, 0.0), &p, None, &[]), &mut SimRng::seeded(1));
    let (img, truth) = (&f.image, &f.truth);
    let pixels = |class: PixelClass| {
        (0..480u32)
            .flat_map(move |v| (0..640u32).map(move |u| (u, v)))
            .filter(move |&(u, v)| truth.class_at(u, v) == Some(class))
    };
    assert!(truth.count(PixelClass::Line) > 2000, "{}", truth.count(PixelClass::Line));
    let line_y = mean(pixels(PixelClass::Line).map(|(u, v)| f64::from(img.yuv(u, v)[0])));
    let grass_y = mean(pixels(PixelClass::Field).map(|(u, v)| f64::from(img.yuv(u, v)[0])));
    let saturated = pixels(PixelClass::Line).filter(|&(u, v)| img.yuv(u, v)[0] == 255).count();
    assert!(line_y > grass_y + 60.0 && line_y < 240.0, "line {line_y}, grass {grass_y}");
    assert!(saturated * 100 < truth.count(PixelClass::Line), "{saturated} saturated");
    for (u, v) in pixels(PixelClass::Field).step_by(97) {
        let [_, cu, cv] = img.yuv(u, v);
        assert!(cu < 128 && cv < 128, "grass at ({u}, {v}) is not green: {cu} {cv}");
    }
}

#[test]
fn the_ball_is_orange_where_the_projection_puts_it_and_lit_from_above() {
    let mut s = setup(&quiet());
    let p = pose(0.5, 0.0, 0.35, 0.0);
    let robot = Pose2::new(0.5, 1.0, 0.3);
    let ball_ground = robot.to_field(Point2::<Robot>::new(1.2, 0.1));
    let ball = s.renderer.ball_at(ball_ground);
    let f = s.renderer.render(&request(&s.projector, robot, &p, Some(ball), &[]), &mut SimRng::seeded(2));
    let b = f.truth.ball.expect("the ball is in front");
    let contact = s.projector.ground_to_pixel(Point2::<Robot>::new(1.2, 0.1), &p).unwrap();
    let g = b.ground_contact.unwrap();
    assert!((g.u - contact.u).abs() < 1e-6 && (g.v - contact.v).abs() < 1e-6, "{g:?} vs {contact:?}");
    // 0.05 m at about 1.3 m: about F·0.05/1.3 ≈ 21 px.
    assert!((15.0..30.0).contains(&b.radius), "{b:?}");
    assert!(b.visible_share > 0.85 && b.visible_share <= 1.0, "{b:?}");
    assert!(b.centre.v < contact.v && (b.centre.v - (contact.v - b.radius)).abs() < 0.2 * b.radius, "{b:?}");
    let (cu, cv) = (b.centre.u as u32, b.centre.v as u32);
    assert_eq!(f.truth.class_at(cu, cv), Some(PixelClass::Ball));
    let [_, u, v] = f.image.yuv(cu, cv);
    assert!(v > 160 && u < 110, "not orange: {u} {v}");
    let r = (b.radius * 0.7) as u32;
    let (top, bottom) = (f.image.yuv(cu, cv - r)[0], f.image.yuv(cu, cv + r)[0]);
    assert!(top > bottom + 30, "top {top}, bottom {bottom}");
}

#[test]
fn robots_hide_what_is_behind_them_and_wear_their_team_colour() {
    let mut s = setup(&quiet());
    let p = pose(0.5, 0.0, 0.25, 0.0);
    let robot = Pose2::new(0.0, 0.0, 0.0);
    let ball = s.renderer.ball_at(Point2::new(3.0, 0.0));
    let open = s.renderer.render(&request(&s.projector, robot, &p, Some(ball), &[]), &mut SimRng::seeded(3));
    assert!(open.truth.ball.unwrap().visible_share > 0.8);
    let blocker = [OtherRobot { pose: Pose2::new(1.5, 0.0, 0.4), team: TeamColour::Magenta }];
    let hidden = s.renderer.render(&request(&s.projector, robot, &p, Some(ball), &blocker), &mut SimRng::seeded(3));
    let b = hidden.truth.ball.unwrap();
    assert!(b.visible_share < 0.05, "{b:?}");
    assert_eq!(hidden.truth.class_at(b.centre.u as u32, b.centre.v as u32), Some(PixelClass::Robot));
    // The jersey band shows magenta: V well above 128.
    let jersey = (0..480u32)
        .filter(|&v| hidden.truth.class_at(320, v) == Some(PixelClass::Robot))
        .filter(|&v| hidden.image.yuv(320, v)[2] > 160)
        .count();
    assert!(jersey > 3, "{jersey}");
}

#[test]
fn frames_are_deterministic_per_seed_and_the_noise_changes_with_it() {
    let mut s = setup(&CameraImageParams::builtin());
    let p = pose(0.5, 0.0, 0.3, 0.0);
    let projector = s.projector.clone();
    let r = request(&projector, Pose2::new(0.0, 0.0, 0.0), &p, None, &[]);
    let a = s.renderer.render(&r, &mut SimRng::seeded(7));
    let b = s.renderer.render(&r, &mut SimRng::seeded(7));
    let c = s.renderer.render(&r, &mut SimRng::seeded(8));
    assert_eq!(a.image, b.image);
    assert_eq!(a.truth, c.truth, "the truth has no noise");
    let differ = a.image.yuyv().iter().zip(c.image.yuyv()).filter(|(x, y)| x != y).count();
    assert!(differ > a.image.yuyv().len() / 2, "{differ}");
}

/// The steepest step of Y along the image row through the halfway line.
fn steepest_step(s: &mut Setup, rate: [f64; 2]) -> i32 {
    let p = pose(0.5, 0.0, 0.45, std::f64::consts::FRAC_PI_2);
    // Looking left, along the halfway line, 0.3 m to its left.
    let robot = Pose2::new(-0.3, -1.5, 0.0);
    let projector = s.projector.clone();
    let r =
        FrameRequest { robot, projector: &projector, pose: &p, ball: None, others: &[], head_rate: rate, time: 0.0 };
    let f = s.renderer.render(&r, &mut SimRng::seeded(4));
    let v =
        (0..480).rev().find(|&v| (0..640).any(|u| f.truth.class_at(u, v) == Some(PixelClass::Line))).expect("a line");
    assert!(v > 300, "the line is far: row {v}");
    (1..640).map(|u| (i32::from(f.image.yuv(u, v)[0]) - i32::from(f.image.yuv(u - 1, v)[0])).abs()).max().unwrap()
}

#[test]
fn a_fast_head_turn_blurs_the_line_edges() {
    let mut s = setup(&quiet());
    let sharp = steepest_step(&mut s, [0.0, 0.0]);
    let blurred = steepest_step(&mut s, [3.0, 0.0]);
    assert!(sharp > 40 && blurred * 3 < sharp, "sharp {sharp}, blurred {blurred}");
}

#[test]
fn the_light_changes_over_time() {
    let mut s = setup(&quiet());
    let p = pose(0.5, 0.0, 0.4, 0.0);
    let projector = s.projector.clone();
    let mut brightness = |time: f64| {
        let r = FrameRequest {
            robot: Pose2::new(1.0, 1.0, 0.0),
            projector: &projector,
            pose: &p,
            ball: None,
            others: &[],
            head_rate: [0.0; 2],
            time,
        };
        let f = s.renderer.render(&r, &mut SimRng::seeded(5));
        mean(f.image.yuyv().iter().step_by(2).map(|&y| f64::from(y)))
    };
    let levels: Vec<f64> = (0..8).map(|k| brightness(f64::from(k) * 6.0)).collect();
    let (lo, hi) = levels.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    assert!(hi - lo > 3.0, "{levels:?}");
    assert_eq!(brightness(12.0), levels[2]);
}

#[test]
fn corners_are_darker_than_the_centre() {
    let mut params = quiet();
    params.lighting.field_amplitude = 0.0;
    params.lighting.cloud_amplitude = 0.0;
    params.carpet.mottle_amplitude = 0.0;
    params.carpet.stripe_amplitude = 0.0;
    params.carpet.fine_amplitude = 0.0;
    let mut s = setup(&params);
    // Straight down at bare carpet: every pixel the same but for the lens.
    let p = pose(0.5, 0.0, 1.5, 0.0);
    let f = s.renderer.render(&request(&s.projector, Pose2::new(2.0, 1.0, 0.0), &p, None, &[]), &mut SimRng::seeded(6));
    let (centre, corner) = (f.image.yuv(320, 240)[0], f.image.yuv(2, 2)[0]);
    assert!(f64::from(corner) < 0.8 * f64::from(centre), "centre {centre}, corner {corner}");
}

#[test]
fn bad_parameters_are_refused() {
    let text = include_str!("../../../../../assets/sim/camera_image.toml");
    for (from, to, expected) in [
        ("line_cell = 0.01", "line_cell = 0.05", "line_cell"),
        ("vignetting = 0.3", "vignetting = 1.5", "vignetting"),
        ("direction = [0.35, 0.25, 0.9]", "direction = [0.35, 0.25, -0.9]", "direction"),
        ("y_sigma = 2.5", "y_sigma = -1.0", "y_sigma"),
    ] {
        assert!(text.contains(from), "{from}");
        let e = CameraImageParams::from_toml(&text.replacen(from, to, 1), "x.toml").unwrap_err();
        assert!(e.message.contains(expected), "{expected}: {e}");
    }
}

/// Writes example frames to /tmp for a look (`cargo test -p touchline-sim
/// --release --lib camera_image -- --ignored`).
#[test]
#[ignore]
fn write_example_frames() {
    let profile = crate::fixtures::spl();
    let mut params = CameraImageParams::builtin();
    let cameras = CameraParams::builtin();
    let top = Projector::new(&cameras.top);
    let bottom = Projector::new(&cameras.bottom);
    let others = [
        OtherRobot { pose: Pose2::new(1.6, 0.6, 2.8), team: TeamColour::Magenta },
        OtherRobot { pose: Pose2::new(3.2, -1.2, 3.0), team: TeamColour::Magenta },
        OtherRobot { pose: Pose2::new(2.4, 1.8, -2.0), team: TeamColour::Cyan },
        OtherRobot { pose: Pose2::new(4.1, 0.2, 3.1), team: TeamColour::Magenta },
    ];
    let robot = Pose2::new(0.3, -0.4, 0.15);
    let write = |name: &str, params: &CameraImageParams, projector: &Projector, p: CameraPose, rate: [f64; 2]| {
        let mut r = CameraRenderer::new(&profile, params);
        let ball = Some(r.ball_at(robot.to_field(Point2::<Robot>::new(0.9, 0.15))));
        let req = FrameRequest { robot, projector, pose: &p, ball, others: &others, head_rate: rate, time: 3.0 };
        let f = r.render(&req, &mut SimRng::seeded(11));
        let rgb = f.image.to_rgb();
        image::save_buffer(
            format!("/tmp/{name}.png"),
            &rgb,
            f.image.width(),
            f.image.height(),
            image::ExtendedColorType::Rgb8,
        )
        .unwrap();
    };
    write("render_top", &params, &top, pose(0.51, 0.0, 0.12, 0.0), [0.0; 2]);
    write("render_bottom", &params, &bottom, pose(0.47, 0.0, 0.75, 0.1), [0.0; 2]);
    params.shadows.band_brightness = 0.55;
    write("render_shadow", &params, &top, pose(0.51, 0.0, 0.3, 0.25), [0.0; 2]);
    write("render_blur", &params, &top, pose(0.51, 0.0, 0.2, 0.0), [2.5, 0.0]);
}
