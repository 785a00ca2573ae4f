//! Rendered NAO camera images (issue 23): the YUV 4:2:2 frame a humanoid's
//! camera grabs on an SPL field, with the ground truth to score the NAO
//! vision of thesis §5.3 (its scan lines, line points, Algorithm 1's orange
//! ball, the goal posts) against.
//!
//! Each pixel's ray is the pinhole ray of [`Projector`] (thesis eq. 5.1–5.8
//! and §5.2.1.1: a camera that rolls, then pitches, then yaws): the camera's
//! rotation is built once a frame, so a pixel costs a few multiplies and one
//! division, and its ground point is [`Projector::pixel_to_ground`]'s. The
//! scene ([`super::camera_scene`]) is raster lookups on the floor and walls;
//! objects (goals, ball, robots) are ray-tested only inside their projected
//! bounding boxes, against a depth buffer.
//!
//! Realism, all from `assets/sim/camera_image.toml`: carpet texture, a
//! smooth light field across the floor with drifting clouds and a slow gain
//! change over time, soft shadows of robots and ball, an optional hard
//! window shadow, lit-from-above shading (the ball's bright top and dark
//! bottom, thesis §4.3.3 Fig. 4.17), motion blur from the head's angular
//! speed over the exposure, vignetting, and Gaussian sensor noise (from a
//! table, with a per-frame random offset). Radial distortion `k1` is
//! supported but zero (issue 24).

pub use super::camera_image_params::*;
use super::camera_scene::{
    FIXED_UNIT, NO_LINE, OtherRobot, Primitive, Shape, StaticScene, TILE, Yuvf, fixed, intersect, perimeter, push_robot,
};
use super::camera_truth::{BallTruth, FrameTruth, PixelClass, PostFootTruth};
use nalgebra::{Rotation3, Vector3};
use touchline_agent::frames::{Field, Point2, Point3, Pose2};
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::projection::{CameraConfig, Pixel, Projector};
use touchline_agent::league::{LeagueProfile, goal_posts};
use touchline_agent::math::rng::SimRng;
use touchline_agent::vision::yuv_image::YuvImage;

/// The bottom camera at 320 × 240: the same lens with pixels twice the
/// size, so that every ray stays where it was.
pub fn half_size_projector(camera: &CameraConfig) -> Projector {
    let mut c = camera.clone();
    let i = &mut c.intrinsics;
    i.pixel_size *= 2.0;
    i.ccd_centre = [i.ccd_centre[0] / 2.0, i.ccd_centre[1] / 2.0];
    i.image_size = [i.image_size[0] / 2, i.image_size[1] / 2];
    Projector::new(&c)
}

/// What one frame shows.
#[derive(Clone, Copy, Debug)]
pub struct FrameRequest<'a> {
    /// The observing robot's true pose on the field.
    pub robot: Pose2,
    /// Its true camera model (`HumanoidSim::projector`).
    pub projector: &'a Projector,
    /// Its true camera pose (`HumanoidSim::true_camera_pose`).
    pub pose: &'a CameraPose,
    /// The ball's centre (see [`CameraRenderer::ball_at`]); None: no ball.
    pub ball: Option<Point3<Field>>,
    /// Every other robot on the field.
    pub others: &'a [OtherRobot],
    /// The head's angular speed, [yaw, pitch] rad/s: blurs along u and v.
    pub head_rate: [f64; 2],
    /// Simulated time, s (the light changes with it).
    pub time: f64,
}

/// One rendered frame: the image and what it really shows.
#[derive(Clone, Debug)]
pub struct RenderedFrame {
    pub image: YuvImage,
    pub truth: FrameTruth,
}

/// The camera, in the field frame, for one frame.
#[derive(Clone, Copy, Debug)]
struct Camera {
    origin: [f64; 3],
    /// The rotation's columns: the focal axis (× F), the image's left, up.
    axis: [f64; 3],
    left: [f64; 3],
    up: [f64; 3],
    /// F = focal length / pixel size, px; the CCD centre, px.
    f: f64,
    cu: f64,
    cv: f64,
    k1: f64,
    width: usize,
    height: usize,
}

impl Camera {
    /// The ray through pixel (u, v)'s centre (not normalised).
    #[inline]
    fn ray(&self, u: usize, v: usize) -> [f64; 3] {
        let (mut x, mut y) = (self.cu - (u as f64 + 0.5), self.cv - (v as f64 + 0.5));
        if self.k1 != 0.0 {
            let s = 1.0 + self.k1 * (x * x + y * y) / (self.f * self.f);
            x *= s;
            y *= s;
        }
        [
            self.axis[0] + x * self.left[0] + y * self.up[0],
            self.axis[1] + x * self.left[1] + y * self.up[1],
            self.axis[2] + x * self.left[2] + y * self.up[2],
        ]
    }

    /// A point's pixel and its depth along the focal axis, m.
    fn project(&self, p: [f64; 3]) -> (Pixel, f64) {
        let q = [p[0] - self.origin[0], p[1] - self.origin[1], p[2] - self.origin[2]];
        let dot = |a: [f64; 3]| a[0] * q[0] + a[1] * q[1] + a[2] * q[2];
        let depth = dot(self.axis) / self.f;
        let (x, y) = (dot(self.left), dot(self.up));
        (Pixel::new(self.cu - self.f * x / depth, self.cv - self.f * y / depth), depth)
    }

    /// The pixel rectangle [u0, u1) × [v0, v1) that can show a box.
    fn screen_box(&self, b: [[f64; 3]; 2]) -> Option<[usize; 4]> {
        let (mut u0, mut v0, mut u1, mut v1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut whole = self.k1 != 0.0;
        for k in 0..8 {
            let p = [b[k & 1][0], b[(k >> 1) & 1][1], b[(k >> 2) & 1][2]];
            let (px, depth) = self.project(p);
            if depth <= 1e-3 {
                whole = true;
                break;
            }
            (u0, u1, v0, v1) = (u0.min(px.u), u1.max(px.u), v0.min(px.v), v1.max(px.v));
        }
        let (w, h) = (self.width as f64, self.height as f64);
        if whole {
            // Behind or beside the camera: test every pixel, if any corner is in front.
            let any_front = (0..8).any(|k| self.project([b[k & 1][0], b[(k >> 1) & 1][1], b[(k >> 2) & 1][2]]).1 > 0.0);
            return any_front.then_some([0, 0, self.width, self.height]);
        }
        let (u0, v0) = ((u0 - 1.0).floor().max(0.0), (v0 - 1.0).floor().max(0.0));
        let (u1, v1) = ((u1 + 1.0).ceil().min(w), (v1 + 1.0).ceil().min(h));
        (u0 < u1 && v0 < v1).then_some([u0 as usize, v0 as usize, u1 as usize, v1 as usize])
    }
}

/// The pinhole's F = focal length / pixel size and CCD centre, read back
/// from the projector's horizon (its fields are private): level, the
/// horizon crosses the CCD centre; pitched by `p`, it lies `tan(p)·F` above.
fn intrinsics(projector: &Projector) -> (f64, f64, f64) {
    let pose = |pitch| CameraPose { height: 1.0, position: Point2::new(0.0, 0.0), roll: 0.0, pitch, yaw: 0.0 };
    let [a, b] = projector.horizon(&pose(0.0));
    let (cu, cv) = ((a.u + b.u) / 2.0, a.v);
    let pitch = 0.5f64;
    let [c, _] = projector.horizon(&pose(pitch));
    (((cv - c.v) / pitch.tan()), cu, cv)
}

/// A soft dark disc on the floor.
#[derive(Clone, Copy, Debug)]
struct SoftShadow {
    centre: [f64; 2],
    radius: f64,
    darkness: f64,
}

/// The widest image the floor pass' row buffers hold, px.
const MAX_WIDTH: usize = 1280;

/// Gaussian noise samples, σ = [`NOISE_SCALE`] units, in a table this long.
const NOISE_TABLE: usize = 1 << 18;
const NOISE_SCALE: f32 = 32.0;

/// Renders camera frames of one league's hall; holds the precomputed scene
/// and the per-frame scratch, so rendering allocates nothing once warm.
pub struct CameraRenderer {
    params: CameraImageParams,
    scene: StaticScene,
    ball_radius: f64,
    posts: [Point2<Field>; 4],
    light_dir: [f64; 3],
    grass: Yuvf,
    line: Yuvf,
    floor: Yuvf,
    ceiling: Yuvf,
    ball: Yuvf,
    net: Yuvf,
    noise: Vec<i8>,
    // Per-frame scratch.
    y: Vec<u8>,
    u: Vec<u8>,
    v: Vec<u8>,
    depth: Vec<f32>,
    prims: Vec<Primitive>,
    shadows: Vec<SoftShadow>,
    line_scratch: Vec<u16>,
    vig_u: Vec<f32>,
    vig_v: Vec<f32>,
}

impl CameraRenderer {
    pub fn new(profile: &LeagueProfile, params: &CameraImageParams) -> Self {
        let d = params.lighting.direction;
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let mut rng = SimRng::seeded(params.carpet.seed ^ 0x4e4f495345);
        let noise =
            (0..NOISE_TABLE).map(|_| (rng.normal() as f32 * NOISE_SCALE).round().clamp(-127.0, 127.0) as i8).collect();
        let c = &params.colours;
        Self {
            params: params.clone(),
            scene: StaticScene::new(profile, params),
            ball_radius: profile.ball.radius,
            posts: goal_posts(profile),
            light_dir: [d[0] / n, d[1] / n, d[2] / n],
            grass: Yuvf::from_rgb(c.grass),
            line: Yuvf::from_rgb(c.line),
            floor: Yuvf::from_rgb(c.floor),
            ceiling: Yuvf::from_rgb(c.ceiling),
            ball: Yuvf::from_rgb(c.ball),
            net: Yuvf::from_rgb(c.net),
            noise,
            y: Vec::new(),
            u: Vec::new(),
            v: Vec::new(),
            depth: Vec::new(),
            prims: Vec::new(),
            shadows: Vec::new(),
            line_scratch: Vec::new(),
            vig_u: Vec::new(),
            vig_v: Vec::new(),
        }
    }

    pub fn params(&self) -> &CameraImageParams {
        &self.params
    }

    /// The ball's centre when it lies on the ground at `ground`.
    pub fn ball_at(&self, ground: Point2<Field>) -> Point3<Field> {
        Point3::new(ground.x, ground.y, self.ball_radius)
    }

    /// Renders one frame into a new image and truth.
    pub fn render(&mut self, request: &FrameRequest<'_>, rng: &mut SimRng) -> RenderedFrame {
        let [w, h] = request.projector.image_size();
        let mut frame = RenderedFrame {
            image: YuvImage::filled(w.max(2) & !1, h.max(1), [0, 128, 128]).expect("a valid image size"),
            truth: FrameTruth::new(w, h),
        };
        self.render_into(request, rng, &mut frame);
        frame
    }

    /// Renders one frame into `frame`, reusing its buffers when the size fits.
    /// The image width must be even (YUV 4:2:2).
    pub fn render_into(&mut self, request: &FrameRequest<'_>, rng: &mut SimRng, frame: &mut RenderedFrame) {
        let [w, h] = request.projector.image_size();
        assert!(w >= 2 && w % 2 == 0 && h >= 1, "a YUV 4:2:2 frame needs an even width");
        if frame.image.width() != w || frame.image.height() != h {
            frame.image = YuvImage::filled(w, h, [0, 128, 128]).expect("a valid image size");
        }
        if frame.truth.width != w || frame.truth.height != h {
            frame.truth = FrameTruth::new(w, h);
        }
        let n = w as usize * h as usize;
        for buf in [&mut self.y, &mut self.u, &mut self.v] {
            buf.resize(n, 0);
        }
        self.depth.resize(n, 0.0);
        let cam = self.camera(request);
        let labels = &mut frame.truth.labels;
        self.ground_pass(&cam, request.time, labels);
        self.shadow_pass(&cam, request);
        self.object_pass(&cam, request, labels);
        self.net_pass(&cam);
        self.motion_blur(&cam, request.head_rate);
        self.finish(&cam, request.time, rng, &mut frame.image);
        self.fill_truth(&cam, request, &mut frame.truth);
    }

    fn camera(&self, r: &FrameRequest<'_>) -> Camera {
        let (f, cu, cv) = intrinsics(r.projector);
        let rot = Rotation3::from_euler_angles(r.pose.roll, r.pose.pitch, r.pose.yaw + r.robot.heading);
        let col = |k: usize| -> [f64; 3] {
            let c: Vector3<f64> = rot.matrix().column(k).into();
            [c.x, c.y, c.z]
        };
        let a = col(0);
        let o = r.robot.to_field(r.pose.position);
        let [w, h] = r.projector.image_size();
        Camera {
            origin: [o.x, o.y, r.pose.height],
            axis: [a[0] * f, a[1] * f, a[2] * f],
            left: col(1),
            up: col(2),
            f,
            cu,
            cv,
            k1: self.params.optics.k1,
            width: w as usize,
            height: h as usize,
        }
    }

    /// The light's overall gain at `time` (the hall breathing, clouds passing).
    fn gain(&self, time: f64) -> f64 {
        let l = &self.params.lighting;
        let tau = std::f64::consts::TAU;
        let wave = ((tau * time / l.time_periods[0]).sin() + 0.5 * (tau * time / l.time_periods[1] + 1.0).sin()) / 1.5;
        l.gain * (1.0 + l.time_amplitude * wave)
    }

    fn cloud_offset(&self, time: f64) -> [f64; 2] {
        let v = self.params.lighting.cloud_velocity;
        [v[0] * time, v[1] * time]
    }

    /// The floor, the lines, the walls and the ceiling, everywhere.
    fn ground_pass(&mut self, cam: &Camera, time: f64, labels: &mut [u8]) {
        let (mut y, mut u, mut v, mut depth) = (
            std::mem::take(&mut self.y),
            std::mem::take(&mut self.u),
            std::mem::take(&mut self.v),
            std::mem::take(&mut self.depth),
        );
        let threads = self.params.output.threads.clamp(1, cam.height.max(1));
        let rows = cam.height.div_ceil(threads);
        let n = rows * cam.width;
        let this = &*self;
        std::thread::scope(|scope| {
            let parts = y
                .chunks_mut(n)
                .zip(u.chunks_mut(n))
                .zip(v.chunks_mut(n))
                .zip(labels.chunks_mut(n))
                .zip(depth.chunks_mut(n));
            for (k, ((((y, u), v), l), d)) in parts.enumerate() {
                let rows = k * rows..(k * rows + rows).min(cam.height);
                if k + 1 == threads {
                    this.ground_rows(cam, time, rows, [y, u, v, l], d);
                } else {
                    scope.spawn(move || this.ground_rows(cam, time, rows, [y, u, v, l], d));
                }
            }
        });
        (self.y, self.u, self.v, self.depth) = (y, u, v, depth);
    }

    /// [`CameraRenderer::ground_pass`] for image rows `rows`; the planes
    /// (Y, U, V, label) and depth hold those rows only.
    fn ground_rows(
        &self,
        cam: &Camera,
        time: f64,
        rows: std::ops::Range<usize>,
        planes: [&mut [u8]; 4],
        depth: &mut [f32],
    ) {
        let [ys, us, vs, labels] = planes;
        let s = &self.scene;
        let p = &self.params;
        let w = cam.width;
        let o = cam.origin;
        let cloud_offset = self.cloud_offset(time);
        let cloud_fixed = [(cloud_offset[0] * FIXED_UNIT) as i32, (cloud_offset[1] * FIXED_UNIT) as i32];
        let cloud_amp = p.lighting.cloud_amplitude as f32;
        let fine_amp = p.carpet.fine_amplitude as f32;
        // The blades' contrast falls as fine_fade_distance / distance; the
        // distance is h·|d|/−d_z with |d| ≈ F (within the field of view's cos).
        let fade_k = (p.carpet.fine_fade_distance / (o[2] * cam.f)) as f32;
        let band = &p.shadows;
        let band_on = band.band_brightness != 1.0 && band.band_width > 0.0;
        let [chx, chy] = s.carpet_half;
        let [rhx, rhy] = s.room_half;
        let hw = s.half_line_width;
        let (du, dv) = ([-cam.left[0], -cam.left[1], -cam.left[2]], [-cam.up[0], -cam.up[1], -cam.up[2]]);
        let (fine_shift, fine_mask) = (s.fine_shift, (TILE - 1) as i32);
        let (grass, line, floor) = (self.grass, self.line, self.floor);
        assert!(w <= MAX_WIDTH, "images are at most {MAX_WIDTH} px wide");
        let (mut ray_z, mut ground_x, mut ground_y) = ([0.0f64; MAX_WIDTH], [0.0f64; MAX_WIDTH], [0.0f64; MAX_WIDTH]);
        for v in rows.clone() {
            let row = (v - rows.start) * w;
            let (yr, ur, vr) = (&mut ys[row..row + w], &mut us[row..row + w], &mut vs[row..row + w]);
            let (lr, dr) = (&mut labels[row..row + w], &mut depth[row..row + w]);
            // First the whole row's rays and ground points, branch-free so
            // that the compiler vectorises it; then the lookups per pixel.
            for (u, ((r, gx), gy)) in ray_z.iter_mut().zip(&mut ground_x).zip(&mut ground_y).enumerate().take(w) {
                let d = cam.ray(u, v);
                let t = o[2] / -d[2];
                (*r, *gx, *gy) = (d[2], o[0] + t * d[0], o[1] + t * d[1]);
            }
            for u in 0..w {
                let (colour, label, depth);
                let (gx, gy) = (ground_x[u], ground_y[u]);
                let ground = (ray_z[u] < 0.0 && gx.abs() <= rhx && gy.abs() <= rhy).then(|| {
                    let a = -1.0 / ray_z[u];
                    (a, o[2] * a, gx, gy)
                });
                let d = cam.ray(u, v);
                if let Some((a, t, gx, gy)) = ground {
                    let (fx, fy) = (fixed(gx), fixed(gy));
                    let fine = s.fine[(((fy >> fine_shift) & fine_mask) as usize) * TILE
                        + ((fx >> fine_shift) & fine_mask) as usize];
                    let fade = (fade_k * -d[2] as f32).min(1.0);
                    let tex = 1.0 + fine_amp * fade * fine;
                    let cloud = s.cloud_fixed(fx - cloud_fixed[0], fy - cloud_fixed[1]);
                    let mut light = s.coarse[s.coarse_grid.index_fixed(fx, fy)] * (1.0 + cloud_amp * cloud);
                    if band_on
                        && ((gx * band.band_normal[0] + gy * band.band_normal[1]) - band.band_offset).abs()
                            < band.band_width / 2.0
                    {
                        light *= band.band_brightness as f32;
                    }
                    if gx.abs() <= chx && gy.abs() <= chy {
                        let near = s.line_nearest[s.line_grid.index_fixed(fx, fy)];
                        let mut cover = 0.0f32;
                        let mut on_line = false;
                        if near[0] != NO_LINE {
                            let (mut dist, mut n) = s.features[usize::from(near[0])].distance(gx, gy);
                            if near[1] != NO_LINE {
                                let (d2, n2) = s.features[usize::from(near[1])].distance(gx, gy);
                                if d2 < dist {
                                    (dist, n) = (d2, n2);
                                }
                            }
                            // The pixel's footprint across the line: the ground
                            // point's derivatives along u and v (G = O + h·d/−d_z).
                            let foot = |dd: [f64; 3]| {
                                let gx_ = o[2] * a * (dd[0] + d[0] * a * dd[2]);
                                let gy_ = o[2] * a * (dd[1] + d[1] * a * dd[2]);
                                (gx_ * n[0] + gy_ * n[1]).abs()
                            };
                            let width = (foot(du) + foot(dv)).max(1e-9);
                            cover = ((hw - dist) / width + 0.5).clamp(0.0, 1.0) as f32;
                            on_line = dist <= hw || cover >= 0.5;
                        }
                        colour = grass.mix(line, cover).scaled(light * tex);
                        label = if on_line { PixelClass::Line } else { PixelClass::Field };
                    } else {
                        colour = floor.scaled(light * (1.0 + 0.5 * (tex - 1.0)));
                        label = PixelClass::Beyond;
                    }
                    depth = t;
                } else {
                    (colour, depth) = wall_or_ceiling(s, self.ceiling, o, d);
                    label = PixelClass::Beyond;
                }
                yr[u] = colour.y as u8;
                ur[u] = (colour.u + 128.0) as u8;
                vr[u] = (colour.v + 128.0) as u8;
                lr[u] = label as u8;
                dr[u] = depth as f32;
            }
        }
    }

    /// The robots' and the ball's soft shadows, on the floor only.
    fn shadow_pass(&mut self, cam: &Camera, r: &FrameRequest<'_>) {
        let sp = &self.params.shadows;
        let l = self.light_dir;
        let lean = [-l[0] / l[2], -l[1] / l[2]];
        self.shadows.clear();
        for other in r.others {
            let c = other.pose.position;
            let lift = sp.robot_offset_height;
            self.shadows.push(SoftShadow {
                centre: [c.x + lean[0] * lift, c.y + lean[1] * lift],
                radius: sp.robot_radius,
                darkness: sp.robot_darkness,
            });
        }
        if let Some(b) = r.ball {
            self.shadows.push(SoftShadow {
                centre: [b.x + lean[0] * b.z, b.y + lean[1] * b.z],
                radius: self.ball_radius * sp.ball_radius_factor,
                darkness: sp.ball_darkness,
            });
        }
        let o = cam.origin;
        let [rhx, rhy] = self.scene.room_half;
        for sh in &self.shadows {
            let b = [
                [sh.centre[0] - sh.radius, sh.centre[1] - sh.radius, 0.0],
                [sh.centre[0] + sh.radius, sh.centre[1] + sh.radius, 0.0],
            ];
            let Some([u0, v0, u1, v1]) = cam.screen_box(b) else { continue };
            for v in v0..v1 {
                for u in u0..u1 {
                    let d = cam.ray(u, v);
                    if d[2] >= 0.0 {
                        continue;
                    }
                    let t = o[2] / -d[2];
                    let (gx, gy) = (o[0] + t * d[0], o[1] + t * d[1]);
                    if gx.abs() > rhx || gy.abs() > rhy {
                        continue;
                    }
                    let q = ((gx - sh.centre[0]).powi(2) + (gy - sh.centre[1]).powi(2)) / (sh.radius * sh.radius);
                    if q >= 1.0 {
                        continue;
                    }
                    let k = (1.0 - sh.darkness * (1.0 - q) * (1.0 - q)) as f32;
                    let i = v * cam.width + u;
                    self.y[i] = (f32::from(self.y[i]) * k) as u8;
                    self.u[i] = ((f32::from(self.u[i]) - 128.0) * k + 128.0) as u8;
                    self.v[i] = ((f32::from(self.v[i]) - 128.0) * k + 128.0) as u8;
                }
            }
        }
    }

    /// The goals, the other robots and the ball, against the depth buffer.
    fn object_pass(&mut self, cam: &Camera, r: &FrameRequest<'_>, labels: &mut [u8]) {
        self.prims.clear();
        self.prims.extend_from_slice(&self.scene.goals);
        let cloud_offset = self.cloud_offset(r.time);
        let cloud_amp = self.params.lighting.cloud_amplitude as f32;
        for other in r.others {
            let c = other.pose.position;
            let light = self.scene.floor_light(c.x, c.y, cloud_offset, cloud_amp);
            push_robot(&mut self.prims, other, &self.params, light);
        }
        if let Some(b) = r.ball {
            let bl = &self.params.ball;
            self.prims.push(Primitive {
                shape: Shape::Sphere { centre: [b.x, b.y, b.z], radius: self.ball_radius },
                material: super::camera_scene::Material {
                    base: self.ball,
                    band: None,
                    top_bottom: Some([bl.top_brightness as f32, bl.bottom_brightness as f32]),
                    light: self.scene.floor_light(b.x, b.y, cloud_offset, cloud_amp),
                },
                class: PixelClass::Ball,
            });
        }
        let (ambient, diffuse) = (self.params.lighting.ambient, self.params.lighting.diffuse);
        let l = self.light_dir;
        let o = cam.origin;
        for prim in &self.prims {
            let Some([u0, v0, u1, v1]) = cam.screen_box(prim.shape.bounds()) else { continue };
            let m = &prim.material;
            for v in v0..v1 {
                for u in u0..u1 {
                    let i = v * cam.width + u;
                    let d = cam.ray(u, v);
                    let Some((t, n)) = intersect(&prim.shape, o, d, f64::from(self.depth[i])) else { continue };
                    let z = o[2] + t * d[2];
                    let base = match m.band {
                        Some(([z0, z1], c)) if (z0..=z1).contains(&z) => c,
                        _ => m.base,
                    };
                    let shade = match m.top_bottom {
                        Some([top, bottom]) => bottom + (top - bottom) * (n[2] as f32 + 1.0) / 2.0,
                        None => (ambient + diffuse * (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]).max(0.0)) as f32,
                    };
                    let c = base.scaled(shade * m.light);
                    self.y[i] = c.y as u8;
                    self.u[i] = (c.u + 128.0) as u8;
                    self.v[i] = (c.v + 128.0) as u8;
                    self.depth[i] = t as f32;
                    labels[i] = prim.class as u8;
                }
            }
        }
    }

    /// The goals' nets: a see-through veil over whatever lies behind them.
    fn net_pass(&mut self, cam: &Camera) {
        let alpha = self.params.goal.net_opacity as f32;
        if alpha <= 0.0 {
            return;
        }
        let o = cam.origin;
        let net = self.net.scaled(self.params.lighting.ambient as f32 + self.params.lighting.diffuse as f32 * 0.5);
        for panel in &self.scene.nets {
            let Some([u0, v0, u1, v1]) = cam.screen_box(panel.bounds()) else { continue };
            for v in v0..v1 {
                for u in u0..u1 {
                    let i = v * cam.width + u;
                    let Some(t) = panel.intersect(o, cam.ray(u, v)) else { continue };
                    if t as f32 >= self.depth[i] {
                        continue;
                    }
                    let mix = |c: u8, n: f32, centre: f32| {
                        ((f32::from(c) - centre) * (1.0 - alpha) + n * alpha + centre) as u8
                    };
                    self.y[i] = mix(self.y[i], net.y, 0.0);
                    self.u[i] = mix(self.u[i], net.u, 128.0);
                    self.v[i] = mix(self.v[i], net.v, 128.0);
                }
            }
        }
    }

    /// A box blur along u for the head's yaw and along v for its pitch, as
    /// long as the image moves during the exposure.
    fn motion_blur(&mut self, cam: &Camera, rate: [f64; 2]) {
        let o = &self.params.optics;
        let length = |r: f64| (r.abs() * o.exposure_time * cam.f).min(o.max_blur).round() as usize;
        let (lu, lv) = (length(rate[0]), length(rate[1]));
        let (w, h) = (cam.width, cam.height);
        for plane in [&mut self.y, &mut self.u, &mut self.v] {
            if lu >= 2 {
                for row in plane.chunks_exact_mut(w) {
                    box_blur(row, 1, w, lu, &mut self.line_scratch);
                }
            }
            if lv >= 2 {
                for col in 0..w {
                    box_blur(&mut plane[col..], w, h, lv, &mut self.line_scratch);
                }
            }
        }
    }

    /// Gain, vignetting and sensor noise; packs the planes into YUYV. (`+ 0.5`
    /// then a saturating cast rounds and clamps: `round` is a libm call.)
    fn finish(&mut self, cam: &Camera, time: f64, rng: &mut SimRng, image: &mut YuvImage) {
        let (w, h) = (cam.width, cam.height);
        let gain = self.gain(time) as f32;
        let vig = self.params.optics.vignetting as f32;
        let r2 = (cam.cu.max(w as f64 - cam.cu).powi(2) + cam.cv.max(h as f64 - cam.cv).powi(2)) as f32;
        self.vig_u.clear();
        self.vig_u.extend((0..w).map(|u| ((u as f64 + 0.5 - cam.cu).powi(2)) as f32 / r2));
        self.vig_v.clear();
        self.vig_v.extend((0..h).map(|v| ((v as f64 + 0.5 - cam.cv).powi(2)) as f32 / r2));
        let ny = self.params.noise.y_sigma as f32 / NOISE_SCALE;
        let nc = self.params.noise.chroma_sigma as f32 / NOISE_SCALE;
        let mut k = (rng.next_u64() as usize) & (NOISE_TABLE - 1);
        let noise = &self.noise;
        let out = image.yuyv_mut();
        for v in 0..h {
            let vv = self.vig_v[v];
            let row = v * w;
            for pair in 0..w / 2 {
                let (u0, i0) = (2 * pair, row + 2 * pair);
                let g0 = gain * (1.0 - vig * (self.vig_u[u0] + vv));
                let g1 = gain * (1.0 - vig * (self.vig_u[u0 + 1] + vv));
                let mut next = || {
                    k = (k + 1) & (NOISE_TABLE - 1);
                    f32::from(noise[k])
                };
                let y0 = f32::from(self.y[i0]) * g0 + ny * next();
                let y1 = f32::from(self.y[i0 + 1]) * g1 + ny * next();
                let gm = (g0 + g1) / 2.0;
                let cu = (f32::from(self.u[i0]) + f32::from(self.u[i0 + 1])) / 2.0 - 128.0;
                let cv = (f32::from(self.v[i0]) + f32::from(self.v[i0 + 1])) / 2.0 - 128.0;
                let uu = cu * gm + 128.0 + nc * next();
                let vvv = cv * gm + 128.0 + nc * next();
                let q = &mut out[2 * i0..2 * i0 + 4];
                q[0] = (y0 + 0.5) as u8;
                q[1] = (uu + 0.5) as u8;
                q[2] = (y1 + 0.5) as u8;
                q[3] = (vvv + 0.5) as u8;
            }
        }
    }

    fn fill_truth(&self, cam: &Camera, r: &FrameRequest<'_>, truth: &mut FrameTruth) {
        let (w, h) = (cam.width, cam.height);
        truth.ball = r.ball.and_then(|b| {
            let c = [b.x, b.y, b.z];
            let (centre, depth) = cam.project(c);
            if depth <= 0.0 {
                return None;
            }
            let q = [c[0] - cam.origin[0], c[1] - cam.origin[1], c[2] - cam.origin[2]];
            let dist = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
            let rr = self.ball_radius;
            let radius = if dist > rr { cam.f * rr / (dist * dist - rr * rr).sqrt() } else { f64::INFINITY };
            let reach = (2.0 * radius + 2.0).min(1e6);
            // The ball's box in the image, empty when it lies beside it.
            let (ua, ub) = (
                ((centre.u - reach).clamp(0.0, w as f64)) as usize,
                ((centre.u + reach).clamp(0.0, w as f64)) as usize,
            );
            let (va, vb) = (
                ((centre.v - reach).clamp(0.0, h as f64)) as usize,
                ((centre.v + reach).clamp(0.0, h as f64)) as usize,
            );
            let mut seen = 0usize;
            for v in va..vb {
                seen += truth.labels[v * w + ua..v * w + ub.max(ua)]
                    .iter()
                    .filter(|&&l| l == PixelClass::Ball as u8)
                    .count();
            }
            let area = std::f64::consts::PI * radius * radius;
            let contact = cam.project([b.x, b.y, 0.0]);
            Some(BallTruth {
                centre,
                radius,
                visible_share: (seen as f64 / area).min(1.0),
                ground_contact: (contact.1 > 0.0).then_some(contact.0),
            })
        });
        truth.post_feet.clear();
        for (index, p) in self.posts.iter().enumerate() {
            let (pixel, depth) = cam.project([p.x, p.y, 0.0]);
            let above = pixel.v - 1.5;
            if depth <= 0.0 || !(0.0..w as f64).contains(&pixel.u) || !(0.0..h as f64).contains(&pixel.v) || above < 0.0
            {
                continue;
            }
            if truth.class_at(pixel.u as u32, above as u32) == Some(PixelClass::Goal) {
                truth.post_feet.push(PostFootTruth { index, pixel });
            }
        }
    }
}

/// What a ray that misses the floor meets: a wall, or the ceiling above.
#[inline]
fn wall_or_ceiling(s: &StaticScene, ceiling: Yuvf, o: [f64; 3], d: [f64; 3]) -> (Yuvf, f64) {
    let [rhx, rhy] = s.room_half;
    let reach = |d: f64, o: f64, half: f64| {
        if d > 0.0 {
            (half - o) / d
        } else if d < 0.0 {
            (-half - o) / d
        } else {
            f64::INFINITY
        }
    };
    let (tx, ty) = (reach(d[0], o[0], rhx), reach(d[1], o[1], rhy));
    let t = tx.min(ty);
    let z = o[2] + t * d[2];
    if z > s.wall_height || !t.is_finite() {
        return (ceiling, f64::INFINITY);
    }
    let (x, y) = (o[0] + t * d[0], o[1] + t * d[1]);
    let side = if tx < ty {
        if d[0] > 0.0 { 0 } else { 2 }
    } else if d[1] > 0.0 {
        1
    } else {
        3
    };
    let along = perimeter(s.room_half, side, x, y);
    let i = ((along * s.wall_inv_cell) as usize).min(s.wall_nx - 1);
    let j = ((z.max(0.0) * s.wall_inv_cell) as usize).min(s.wall_ny - 1);
    (s.wall_palette[usize::from(s.wall[j * s.wall_nx + i])], t)
}

/// An in-place box blur of `n` samples `stride` apart over a window of
/// `length` samples centred on each (the edges repeat the last sample).
fn box_blur(data: &mut [u8], stride: usize, n: usize, length: usize, scratch: &mut Vec<u16>) {
    scratch.clear();
    scratch.extend((0..n).map(|i| u16::from(data[i * stride])));
    let before = length / 2;
    let after = length - 1 - before;
    let at = |i: isize| u32::from(scratch[i.clamp(0, n as isize - 1) as usize]);
    let mut sum: u32 = (-(before as isize)..=after as isize).map(at).sum();
    let len = length as u32;
    for i in 0..n {
        data[i * stride] = ((sum + len / 2) / len) as u8;
        sum += at(i as isize + after as isize + 1);
        sum -= at(i as isize - before as isize);
    }
}

#[cfg(test)]
mod tests;
