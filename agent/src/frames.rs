//! Typed 2D coordinate frames.
//!
//! A point carries the frame it is expressed in, so that mixing a
//! robot-relative measurement with a field position without a transform is a
//! compile error. Field frame: origin at the centre, x towards the opponent
//! goal, y to the left. Robot frame: x forward, y left. Angles are radians,
//! counter-clockwise.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::marker::PhantomData;
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// Marker for a coordinate frame.
pub trait Frame: Copy + Default + fmt::Debug + PartialEq + 'static {}

/// The field frame, shared by the whole team.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct Field;
/// The frame of one robot: x forward, y left, origin at the robot centre.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct Robot;
impl Frame for Field {}
impl Frame for Robot {}

/// A position in frame `F`, in metres.
#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Point2<F: Frame> {
    pub x: f64,
    pub y: f64,
    #[serde(skip)]
    frame: PhantomData<F>,
}

/// A displacement or velocity in frame `F`.
#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Vec2<F: Frame> {
    pub x: f64,
    pub y: f64,
    #[serde(skip)]
    frame: PhantomData<F>,
}

impl<F: Frame> Point2<F> {
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y, frame: PhantomData }
    }
    pub const fn origin() -> Self {
        Self::new(0.0, 0.0)
    }
    pub fn distance(self, other: Self) -> f64 {
        (self - other).norm()
    }
    /// Distance to the segment from `a` to `b` (to `a` when they coincide).
    pub fn distance_to_segment(self, a: Self, b: Self) -> f64 {
        let ab = b - a;
        let len2 = ab.dot(ab);
        let t = if len2 > 0.0 { ((self - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
        self.distance(a + ab * t)
    }
    /// The vector from the origin of the frame to this point.
    pub fn coords(self) -> Vec2<F> {
        Vec2::new(self.x, self.y)
    }
    pub fn lerp(self, other: Self, t: f64) -> Self {
        self + (other - self) * t
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl<F: Frame> Vec2<F> {
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y, frame: PhantomData }
    }
    pub const fn zero() -> Self {
        Self::new(0.0, 0.0)
    }
    /// A unit vector at `angle` from the frame's x axis.
    pub fn from_angle(angle: f64) -> Self {
        Self::new(angle.cos(), angle.sin())
    }
    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }
    pub fn norm_squared(self) -> f64 {
        self.x * self.x + self.y * self.y
    }
    pub fn angle(self) -> f64 {
        self.y.atan2(self.x)
    }
    pub fn dot(self, other: Self) -> f64 {
        self.x * other.x + self.y * other.y
    }
    /// z component of the 3D cross product.
    pub fn cross(self, other: Self) -> f64 {
        self.x * other.y - self.y * other.x
    }
    pub fn rotated(self, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Self::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
    /// This vector scaled to at most `max` long.
    pub fn clamped(self, max: f64) -> Self {
        let n = self.norm();
        if n > max && n > 0.0 { self * (max / n) } else { self }
    }
    pub fn normalized(self) -> Self {
        let n = self.norm();
        if n > 0.0 { self * (1.0 / n) } else { self }
    }
    /// Perpendicular, rotated +90°.
    pub fn perp(self) -> Self {
        Self::new(-self.y, self.x)
    }
}

macro_rules! debug_impl {
    ($t:ident) => {
        impl<F: Frame> fmt::Debug for $t<F> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{}<{:?}>({:.3}, {:.3})", stringify!($t), F::default(), self.x, self.y)
            }
        }
        impl<F: Frame> PartialEq for $t<F> {
            fn eq(&self, other: &Self) -> bool {
                self.x == other.x && self.y == other.y
            }
        }
        impl<F: Frame> Default for $t<F> {
            fn default() -> Self {
                Self::new(0.0, 0.0)
            }
        }
    };
}
debug_impl!(Point2);
debug_impl!(Vec2);

impl<F: Frame> Sub for Point2<F> {
    type Output = Vec2<F>;
    fn sub(self, o: Self) -> Vec2<F> {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}
impl<F: Frame> Add<Vec2<F>> for Point2<F> {
    type Output = Self;
    fn add(self, v: Vec2<F>) -> Self {
        Self::new(self.x + v.x, self.y + v.y)
    }
}
impl<F: Frame> Sub<Vec2<F>> for Point2<F> {
    type Output = Self;
    fn sub(self, v: Vec2<F>) -> Self {
        Self::new(self.x - v.x, self.y - v.y)
    }
}
impl<F: Frame> AddAssign<Vec2<F>> for Point2<F> {
    fn add_assign(&mut self, v: Vec2<F>) {
        *self = *self + v;
    }
}
impl<F: Frame> Add for Vec2<F> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y)
    }
}
impl<F: Frame> AddAssign for Vec2<F> {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<F: Frame> Sub for Vec2<F> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y)
    }
}
impl<F: Frame> Mul<f64> for Vec2<F> {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        Self::new(self.x * k, self.y * k)
    }
}
impl<F: Frame> Neg for Vec2<F> {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y)
    }
}
/// A position in frame `F` with a height above the ground, in metres: a
/// flying ball (§4.3.3).
#[derive(Clone, Copy, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Point3<F: Frame> {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    #[serde(skip)]
    frame: PhantomData<F>,
}

impl<F: Frame> Point3<F> {
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z, frame: PhantomData }
    }
    /// The point straight below, on the ground.
    pub fn ground(self) -> Point2<F> {
        Point2::new(self.x, self.y)
    }
    pub fn distance(self, other: Self) -> f64 {
        ((self.x - other.x).powi(2) + (self.y - other.y).powi(2) + (self.z - other.z).powi(2)).sqrt()
    }
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl<F: Frame> fmt::Debug for Point3<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Point3({}, {}, {})", self.x, self.y, self.z)
    }
}
impl<F: Frame> PartialEq for Point3<F> {
    fn eq(&self, o: &Self) -> bool {
        self.x == o.x && self.y == o.y && self.z == o.z
    }
}
impl<F: Frame> Default for Point3<F> {
    fn default() -> Self {
        Self::new(0.0, 0.0, 0.0)
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// A robot's pose on the field: where it is and where its front points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    pub position: Point2<Field>,
    /// Heading of the robot's x axis, from the field's x axis, in (−π, π].
    pub heading: f64,
}

impl Pose2 {
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        Self { position: Point2::new(x, y), heading: wrap_angle(heading) }
    }
    /// A robot-relative point expressed in the field frame.
    pub fn to_field(&self, p: Point2<Robot>) -> Point2<Field> {
        self.position + self.vec_to_field(p.coords())
    }
    /// A field point expressed relative to this robot.
    pub fn to_robot(&self, p: Point2<Field>) -> Point2<Robot> {
        let v = self.vec_to_robot(p - self.position);
        Point2::new(v.x, v.y)
    }
    pub fn vec_to_field(&self, v: Vec2<Robot>) -> Vec2<Field> {
        let r = v.rotated(self.heading);
        Vec2::new(r.x, r.y)
    }
    pub fn vec_to_robot(&self, v: Vec2<Field>) -> Vec2<Robot> {
        let r = v.rotated(-self.heading);
        Vec2::new(r.x, r.y)
    }
    /// A robot-relative 3D point in the field frame (heights are shared).
    pub fn to_field3(&self, p: Point3<Robot>) -> Point3<Field> {
        let g = self.to_field(p.ground());
        Point3::new(g.x, g.y, p.z)
    }
    /// A field 3D point relative to this robot.
    pub fn to_robot3(&self, p: Point3<Field>) -> Point3<Robot> {
        let g = self.to_robot(p.ground());
        Point3::new(g.x, g.y, p.z)
    }
    /// Applies a displacement measured in the robot frame (odometry).
    pub fn moved_by(&self, delta: Twist2) -> Pose2 {
        // Integrate along the arc's mid heading: exact for small steps.
        let mid = self.heading + delta.omega * 0.5;
        let d = Vec2::<Robot>::new(delta.vx, delta.vy).rotated(mid);
        Pose2 { position: self.position + Vec2::new(d.x, d.y), heading: wrap_angle(self.heading + delta.omega) }
    }
    /// The same pose seen from the other half's field frame (180° rotation).
    pub fn mirrored(&self) -> Pose2 {
        Pose2::new(-self.position.x, -self.position.y, self.heading + std::f64::consts::PI)
    }
}

/// A velocity (or, integrated over a step, a displacement) in the robot
/// frame: forward, left and counter-clockwise rotation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist2 {
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
}

impl Twist2 {
    pub const ZERO: Twist2 = Twist2 { vx: 0.0, vy: 0.0, omega: 0.0 };
    pub fn linear(&self) -> Vec2<Robot> {
        Vec2::new(self.vx, self.vy)
    }
    pub fn scaled(&self, k: f64) -> Twist2 {
        Twist2 { vx: self.vx * k, vy: self.vy * k, omega: self.omega * k }
    }
    pub fn is_finite(&self) -> bool {
        self.vx.is_finite() && self.vy.is_finite() && self.omega.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_field_round_trip() {
        let pose = Pose2::new(1.0, -2.0, 0.7);
        let p = Point2::<Robot>::new(0.5, 0.25);
        let back = pose.to_robot(pose.to_field(p));
        assert!((back.x - p.x).abs() < 1e-12 && (back.y - p.y).abs() < 1e-12);
    }

    #[test]
    fn forward_point_of_a_robot_facing_left_is_left_on_the_field() {
        let pose = Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let p = pose.to_field(Point2::new(1.0, 0.0));
        assert!(p.x.abs() < 1e-12 && (p.y - 1.0).abs() < 1e-12);
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for k in -20..20 {
            let a = wrap_angle(k as f64 * 0.9);
            assert!(a > -std::f64::consts::PI - 1e-12 && a <= std::f64::consts::PI + 1e-12);
        }
    }

    #[test]
    fn mirroring_twice_is_identity() {
        let p = Pose2::new(3.0, 1.0, 0.3);
        let m = p.mirrored().mirrored();
        assert!((m.position.x - 3.0).abs() < 1e-12 && (m.heading - 0.3).abs() < 1e-12);
    }
}
