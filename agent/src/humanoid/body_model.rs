//! The humanoid's body model (thesis §5.1.1.1, "Proprioception update", and
//! Fig. 5.3): body parts with a mass, and joints with a rotational axis,
//! limits and the translation between the two parts they join.
//!
//! The thesis keeps the model in a configuration file so that a change to
//! the robot's structure is a change of the file; here it is TOML
//! (`assets/robot/nao.toml`), URDF-style: each joint turns its child link
//! about `axis` (in the parent link's frame) at `translation` from the parent
//! link's origin. Fixed frames (the cameras, the soles) hang off a link.
//! Metres, radians, kilograms; x forward, y left, z up.

use crate::config::{ConfigError, parse_toml};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The two NAO cameras.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraId {
    Top,
    Bottom,
}

impl CameraId {
    pub const ALL: [CameraId; 2] = [CameraId::Top, CameraId::Bottom];
}

/// Index of a link in its [`BodyModel`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LinkId(pub(crate) usize);
/// Index of a joint in its [`BodyModel`]; also the index of its angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct JointId(pub(crate) usize);
/// Index of a fixed frame in its [`BodyModel`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameId(pub(crate) usize);

impl LinkId {
    pub fn index(self) -> usize {
        self.0
    }
}
impl JointId {
    pub fn index(self) -> usize {
        self.0
    }
}
impl FrameId {
    pub fn index(self) -> usize {
        self.0
    }
}

/// A body part.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub name: String,
    /// kg.
    pub mass: f64,
}

/// A revolute joint between two links.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub parent: LinkId,
    pub child: LinkId,
    /// Joint origin in the parent link's frame, m.
    pub translation: Vector3<f64>,
    /// Rotation axis in the parent link's frame, unit length.
    pub axis: Unit<Vector3<f64>>,
    /// Limits, rad (`min <= max`).
    pub min: f64,
    pub max: f64,
}

impl Joint {
    /// The child link's frame in the parent's at joint angle `angle` (rad).
    pub fn transform(&self, angle: f64) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.translation), UnitQuaternion::from_axis_angle(&self.axis, angle))
    }
}

/// A frame fixed to a link: a camera, a sole, a hand tip.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedFrame {
    pub name: String,
    pub link: LinkId,
    /// The frame in its link's frame.
    pub transform: Isometry3<f64>,
    /// Its rotation as [roll, pitch, yaw] (Rz(yaw)·Ry(pitch)·Rx(roll)), as
    /// written in the file: camera calibration offsets add to these.
    pub rpy: [f64; 3],
}

/// A validated body model. Joints are ordered so that a joint's parent link
/// is placed before it (the order forward kinematics walks them in).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyModel {
    pub name: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    frames: Vec<FixedFrame>,
    root: LinkId,
    head: LinkId,
    ground_contacts: Vec<FrameId>,
    cameras: [FrameId; 2],
    /// For each link, the joint whose child it is (None for the root).
    parent_joint: Vec<Option<JointId>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyModelFile {
    name: String,
    root: String,
    head: String,
    ground_contacts: Vec<String>,
    cameras: CamerasFile,
    link: Vec<LinkFile>,
    joint: Vec<JointFile>,
    #[serde(default)]
    frame: Vec<FrameFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CamerasFile {
    top: String,
    bottom: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LinkFile {
    name: String,
    mass: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointFile {
    name: String,
    parent: String,
    child: String,
    translation: [f64; 3],
    axis: [f64; 3],
    min: f64,
    max: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameFile {
    name: String,
    link: String,
    translation: [f64; 3],
    /// [roll, pitch, yaw], applied as Rz(yaw)·Ry(pitch)·Rx(roll).
    rpy: [f64; 3],
}

/// Builds a located validation error: the line is that of the `n`-th line
/// (0-based) holding `key = "value"`, or 0 when it is not found.
fn located(text: &str, source_name: &str, key: &str, value: &str, n: usize, message: String) -> ConfigError {
    let quoted = format!("\"{value}\"");
    let line = text
        .lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            t.starts_with(key) && t[key.len()..].trim_start().starts_with('=') && t.contains(&quoted)
        })
        .nth(n)
        .map_or(0, |(i, _)| i + 1);
    ConfigError { source_name: source_name.to_string(), line, column: usize::from(line > 0), message }
}

impl BodyModel {
    /// Parses and validates a body model file (`source_name` names it in errors).
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let file: BodyModelFile = parse_toml(text, source_name)?;
        let err =
            |key: &str, value: &str, n: usize, message: String| located(text, source_name, key, value, n, message);

        let mut link_index: HashMap<&str, usize> = HashMap::new();
        let mut links = Vec::with_capacity(file.link.len());
        for l in &file.link {
            if link_index.insert(l.name.as_str(), links.len()).is_some() {
                return Err(err("name", &l.name, 1, format!("duplicate link `{}`", l.name)));
            }
            if !(l.mass.is_finite() && l.mass >= 0.0) {
                return Err(err("name", &l.name, 0, format!("link `{}`: mass must be finite and >= 0", l.name)));
            }
            links.push(Link { name: l.name.clone(), mass: l.mass });
        }
        let find_link = |name: &str, key: &str, owner: &str| {
            link_index
                .get(name)
                .map(|&i| LinkId(i))
                .ok_or_else(|| err(key, name, 0, format!("{owner}: unknown link `{name}`")))
        };
        let root = find_link(&file.root, "root", "root")?;
        let head = find_link(&file.head, "head", "head")?;

        let mut joint_names: HashMap<&str, ()> = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        let mut raw_joints = Vec::with_capacity(file.joint.len());
        for (i, j) in file.joint.iter().enumerate() {
            let owner = format!("joint `{}`", j.name);
            if joint_names.insert(j.name.as_str(), ()).is_some() {
                return Err(err("name", &j.name, 1, format!("duplicate joint `{}`", j.name)));
            }
            let parent = find_link(&j.parent, "parent", &owner)?;
            let child = find_link(&j.child, "child", &owner)?;
            if child == root {
                return Err(err("name", &j.name, 0, format!("{owner}: the root link `{}` cannot be a child", j.child)));
            }
            if let Some(other) = parent_joint[child.0] {
                let other = &file.joint[other].name;
                return Err(err(
                    "name",
                    &j.name,
                    0,
                    format!("{owner}: link `{}` is already the child of `{other}`", j.child),
                ));
            }
            parent_joint[child.0] = Some(i);
            if !(j.min.is_finite() && j.max.is_finite()) {
                return Err(err("name", &j.name, 0, format!("{owner}: limits must be finite")));
            }
            if j.min > j.max {
                return Err(err(
                    "name",
                    &j.name,
                    0,
                    format!("{owner}: limits inverted (min {} > max {})", j.min, j.max),
                ));
            }
            if j.translation.iter().any(|v| !v.is_finite()) {
                return Err(err("name", &j.name, 0, format!("{owner}: translation must be finite")));
            }
            let axis = Vector3::from(j.axis);
            let norm = axis.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(err("name", &j.name, 0, format!("{owner}: axis must be a finite non-zero vector")));
            }
            raw_joints.push(Joint {
                name: j.name.clone(),
                parent,
                child,
                translation: Vector3::from(j.translation),
                axis: Unit::new_normalize(axis),
                min: j.min,
                max: j.max,
            });
        }

        // Order joints so that each parent link is placed first, keeping the
        // file's order where it allows; a link never placed is detached from
        // the root (or on a cycle).
        let mut placed = vec![false; links.len()];
        placed[root.0] = true;
        let mut used = vec![false; raw_joints.len()];
        let mut order: Vec<usize> = Vec::with_capacity(raw_joints.len());
        let mut progress = true;
        while progress {
            progress = false;
            for (i, j) in raw_joints.iter().enumerate() {
                if !used[i] && placed[j.parent.0] {
                    used[i] = true;
                    placed[j.child.0] = true;
                    order.push(i);
                    progress = true;
                }
            }
        }
        if let Some(orphan) = placed.iter().position(|p| !p) {
            let name = &links[orphan].name;
            return Err(err("name", name, 0, format!("link `{name}` is not connected to the root `{}`", file.root)));
        }
        let joints: Vec<Joint> = order.iter().map(|&i| raw_joints[i].clone()).collect();
        let mut parent_joint = vec![None; links.len()];
        for (i, j) in joints.iter().enumerate() {
            parent_joint[j.child.0] = Some(JointId(i));
        }

        let mut frame_index: HashMap<&str, usize> = HashMap::new();
        let mut frames = Vec::with_capacity(file.frame.len());
        for f in &file.frame {
            let owner = format!("frame `{}`", f.name);
            if frame_index.insert(f.name.as_str(), frames.len()).is_some() || link_index.contains_key(f.name.as_str()) {
                return Err(err("name", &f.name, 1, format!("duplicate frame `{}`", f.name)));
            }
            let link = find_link(&f.link, "link", &owner)?;
            if f.translation.iter().chain(&f.rpy).any(|v| !v.is_finite()) {
                return Err(err("name", &f.name, 0, format!("{owner}: translation and rpy must be finite")));
            }
            let [roll, pitch, yaw] = f.rpy;
            let transform = Isometry3::from_parts(
                Translation3::from(Vector3::from(f.translation)),
                UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            );
            frames.push(FixedFrame { name: f.name.clone(), link, transform, rpy: f.rpy });
        }
        let find_frame = |name: &str, key: &str| {
            frame_index
                .get(name)
                .map(|&i| FrameId(i))
                .ok_or_else(|| err(key, name, 0, format!("{key}: unknown frame `{name}`")))
        };
        if file.ground_contacts.is_empty() {
            return Err(err("ground_contacts", "", 0, "ground_contacts: at least one frame is needed".to_string()));
        }
        let ground_contacts =
            file.ground_contacts.iter().map(|n| find_frame(n, "ground_contacts")).collect::<Result<Vec<_>, _>>()?;
        let cameras = [find_frame(&file.cameras.top, "top")?, find_frame(&file.cameras.bottom, "bottom")?];

        Ok(Self { name: file.name, links, joints, frames, root, head, ground_contacts, cameras, parent_joint })
    }

    /// The built-in NAO model, `assets/robot/nao.toml`.
    pub fn builtin_nao() -> Self {
        Self::from_toml(include_str!("../../../assets/robot/nao.toml"), "assets/robot/nao.toml")
            .expect("the built-in NAO body model is valid")
    }

    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// In forward-kinematics order: a joint's parent link comes before it.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    pub fn frames(&self) -> &[FixedFrame] {
        &self.frames
    }
    /// The torso: every transform of [`crate::humanoid::kinematics`] is relative to it.
    pub fn root(&self) -> LinkId {
        self.root
    }
    /// The link the cameras are on.
    pub fn head(&self) -> LinkId {
        self.head
    }
    /// Frames that can stand on the ground (the soles).
    pub fn ground_contacts(&self) -> &[FrameId] {
        &self.ground_contacts
    }
    pub fn camera(&self, camera: CameraId) -> FrameId {
        match camera {
            CameraId::Top => self.cameras[0],
            CameraId::Bottom => self.cameras[1],
        }
    }
    /// The joint whose child `link` is; None for the root.
    pub fn parent_joint(&self, link: LinkId) -> Option<JointId> {
        self.parent_joint.get(link.0).copied().flatten()
    }

    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name).map(LinkId)
    }
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(JointId)
    }
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name).map(FrameId)
    }
    pub fn joint(&self, id: JointId) -> Option<&Joint> {
        self.joints.get(id.0)
    }
    pub fn link(&self, id: LinkId) -> Option<&Link> {
        self.links.get(id.0)
    }
    pub fn frame(&self, id: FrameId) -> Option<&FixedFrame> {
        self.frames.get(id.0)
    }

    /// Sum of the link masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAO: &str = include_str!("../../../assets/robot/nao.toml");

    #[test]
    fn builtin_nao_has_the_head_chain_and_cameras_of_design_md() {
        let m = BodyModel::builtin_nao();
        let yaw = m.joint(m.joint_id("HeadYaw").unwrap()).unwrap();
        assert_eq!(m.link(yaw.parent).unwrap().name, "Torso");
        assert_eq!(yaw.translation, Vector3::new(0.0, 0.0, 0.1265));
        assert_eq!((yaw.min, yaw.max), (-2.0857, 2.0857));
        assert_eq!(yaw.axis.into_inner(), Vector3::z());
        let pitch = m.joint(m.joint_id("HeadPitch").unwrap()).unwrap();
        assert_eq!((pitch.min, pitch.max), (-0.6720, 0.5149));
        assert_eq!(pitch.child, m.head());
        let top = m.frame(m.camera(CameraId::Top)).unwrap();
        assert_eq!(top.link, m.head());
        assert_eq!(top.transform.translation.vector, Vector3::new(0.05871, 0.0, 0.06364));
        assert!((top.transform.rotation.euler_angles().1 - 0.0209).abs() < 1e-12);
        let bottom = m.frame(m.camera(CameraId::Bottom)).unwrap();
        assert_eq!(bottom.transform.translation.vector, Vector3::new(0.05071, 0.0, 0.01774));
        assert!((bottom.transform.rotation.euler_angles().1 - 0.6929).abs() < 1e-12);
    }

    #[test]
    fn builtin_nao_has_arms_legs_and_a_plausible_mass() {
        let m = BodyModel::builtin_nao();
        assert_eq!(m.joints().len(), 2 + 2 * 5 + 2 * 6);
        for name in ["LShoulderPitch", "RElbowRoll", "LKneePitch", "RAnkleRoll", "LHipYawPitch"] {
            assert!(m.joint_id(name).is_some(), "{name}");
        }
        assert!((m.total_mass() - 5.305).abs() < 0.01, "{}", m.total_mass());
        // Every joint's parent link is placed before it.
        let mut placed = vec![m.root()];
        for j in m.joints() {
            assert!(placed.contains(&j.parent), "{}", j.name);
            placed.push(j.child);
        }
        assert_eq!(m.parent_joint(m.root()), None);
        assert_eq!(m.parent_joint(m.head()), m.joint_id("HeadPitch"));
    }

    fn edited(from: &str, to: &str) -> String {
        assert!(NAO.contains(from), "{from}");
        NAO.replacen(from, to, 1)
    }

    fn line_of(text: &str, needle: &str, nth: usize) -> usize {
        text.lines().enumerate().filter(|(_, l)| l.contains(needle)).nth(nth).unwrap().0 + 1
    }

    #[test]
    fn unknown_parent_is_named_with_its_line() {
        let text = edited("parent = \"Neck\"", "parent = \"Nekc\"");
        let e = BodyModel::from_toml(&text, "nao.toml").unwrap_err();
        assert!(e.message.contains("joint `HeadPitch`") && e.message.contains("unknown link `Nekc`"), "{e}");
        assert_eq!(e.line, line_of(&text, "parent = \"Nekc\"", 0));
        assert!(e.to_string().starts_with(&format!("nao.toml:{}:", e.line)), "{e}");
    }

    #[test]
    fn duplicate_joint_points_at_the_second() {
        let text = edited("name = \"HeadPitch\"", "name = \"HeadYaw\"");
        let e = BodyModel::from_toml(&text, "nao.toml").unwrap_err();
        assert!(e.message.contains("duplicate joint `HeadYaw`"), "{e}");
        assert_eq!(e.line, line_of(&text, "name = \"HeadYaw\"", 1));
    }

    #[test]
    fn inverted_limits_are_rejected() {
        let text = edited("min = -0.6720\nmax = 0.5149", "min = 0.6720\nmax = 0.5149");
        let e = BodyModel::from_toml(&text, "nao.toml").unwrap_err();
        assert!(e.message.contains("HeadPitch") && e.message.contains("limits inverted"), "{e}");
    }

    #[test]
    fn other_bad_models_get_clear_errors() {
        let cases = [
            (edited("mass = 1.04956", "mass = -1.0"), "mass"),
            (edited("axis = [0.0, 1.0, 0.0]", "axis = [0.0, 0.0, 0.0]"), "axis"),
            (edited("top = \"CameraTop\"", "top = \"CameraFront\""), "unknown frame `CameraFront`"),
            (edited("link = \"Head\"", "link = \"Helmet\""), "unknown link `Helmet`"),
            (edited("child = \"Head\"", "child = \"Neck\""), "already the child"),
            (edited("child = \"Neck\"", "child = \"Torso\""), "root link"),
            (edited("ground_contacts = [\"LSole\", \"RSole\"]", "ground_contacts = []"), "at least one"),
        ];
        for (text, expected) in cases {
            let e = BodyModel::from_toml(&text, "nao.toml").unwrap_err();
            assert!(e.message.contains(expected), "{expected}: {e}");
        }
    }

    #[test]
    fn detached_links_are_rejected() {
        // Neck's joint now hangs off Head, which hangs off Neck: a loop cut off from the torso.
        let text = edited("parent = \"Torso\"\nchild = \"Neck\"", "parent = \"Head\"\nchild = \"Neck\"");
        let e = BodyModel::from_toml(&text, "nao.toml").unwrap_err();
        assert!(e.message.contains("not connected to the root"), "{e}");
    }

    #[test]
    fn unknown_fields_are_rejected_with_their_line() {
        let text = edited("mass = 0.60533", "mass = 0.60533\ncolour = \"white\"");
        let e = BodyModel::from_toml(&text, "nao.toml").unwrap_err();
        assert!(e.message.contains("colour"), "{e}");
        assert_eq!(e.line, line_of(&text, "colour", 0));
    }
}
