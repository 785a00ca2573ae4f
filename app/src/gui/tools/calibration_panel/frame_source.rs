//! Where the calibration panel's frames come from (thesis §6.2.2: "a loaded
//! file or a live feed from a NAO robot's camera"): PNG files or a folder
//! of them, the camera-frame channel of a recorded log, or the live stream
//! of the simulated robot, whose camera has hidden offsets and whose frames
//! are rendered from its true pose ([`render`]).
//!
//! A log's camera frames are a foreign channel: one whose topic starts with
//! `camera`, each message one PNG or JPEG file, or a `foxglove.CompressedImage`
//! holding one. Image files are PNG, JPEG or raw YUYV (`.yuv`, of the
//! camera's image size).

use super::head_geometry::neck_joints;
use std::path::{Path, PathBuf};
use touchline_agent::frames::Pose2;
use touchline_agent::humanoid::body_model::{BodyModel, CameraId};
use touchline_agent::humanoid::camera_calibration::CalibrationView;
use touchline_agent::humanoid::camera_pose::{CameraPose, CameraPoseInput, extract_camera_pose};
use touchline_agent::humanoid::projection::{CameraCalibration, CameraConfig, CameraParams, Projector};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::vision::yuv_image::YuvImage;
use touchline_net::log::foxglove::messages::CompressedImage;
use touchline_net::log::reader::LogReader;
use touchline_sim::scenarios::camera_calibration_scenario::{
    CalibrationScenario, chessboard_views, hidden_calibration,
};
use touchline_sim::sensors::camera_render::{CameraImage, GroundScene, RenderColours, render};

/// A log channel of camera frames has a topic starting with this.
pub const CAMERA_TOPIC_PREFIX: &str = "camera";
const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
const JPEG_SIGNATURE: &[u8] = &[0xff, 0xd8, 0xff];
/// The extensions of image files a folder is searched for.
pub const IMAGE_FILE_EXTENSIONS: [&str; 4] = ["png", "jpg", "jpeg", "yuv"];

/// Decodes a PNG image into 8-bit RGB.
pub fn decode_png(bytes: &[u8]) -> Result<CameraImage, String> {
    if !bytes.starts_with(PNG_SIGNATURE) {
        return Err("not a PNG image".into());
    }
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png).map_err(|e| e.to_string())?;
    let rgb = img.to_rgb8();
    Ok(CameraImage { width: rgb.width(), height: rgb.height(), rgb: rgb.into_raw() })
}

/// Decodes a PNG or JPEG file's bytes, or a `foxglove.CompressedImage`
/// message holding one, into 8-bit RGB.
pub fn decode_image(bytes: &[u8]) -> Result<CameraImage, String> {
    if bytes.starts_with(PNG_SIGNATURE) {
        return decode_png(bytes);
    }
    if bytes.starts_with(JPEG_SIGNATURE) {
        let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Jpeg).map_err(|e| e.to_string())?;
        let rgb = img.to_rgb8();
        return Ok(CameraImage { width: rgb.width(), height: rgb.height(), rgb: rgb.into_raw() });
    }
    use prost::Message as _;
    match CompressedImage::decode(bytes) {
        Ok(m) if m.data.starts_with(PNG_SIGNATURE) || m.data.starts_with(JPEG_SIGNATURE) => decode_image(&m.data),
        Ok(m) if !m.format.is_empty() => Err(format!("a {} compressed image: only PNG and JPEG are read", m.format)),
        _ => Err("not a PNG or JPEG image, nor a foxglove.CompressedImage holding one".into()),
    }
}

/// Whether `path` names a raw YUYV frame (`.yuv`).
pub fn is_yuv_file(path: &Path) -> bool {
    path.extension().is_some_and(|x| x.eq_ignore_ascii_case("yuv"))
}

/// Reads an image file: PNG or JPEG, or raw YUYV of `yuv_size` ([width, height]) converted to RGB.
pub fn read_image_file(path: &Path, yuv_size: [u32; 2]) -> Result<CameraImage, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let img = if is_yuv_file(path) {
        YuvImage::from_yuyv(yuv_size[0], yuv_size[1], bytes)
            .map(|y| CameraImage { width: y.width(), height: y.height(), rgb: y.to_rgb() })
            .map_err(|e| e.to_string())
    } else {
        decode_image(&bytes)
    };
    img.map_err(|e| format!("{}: {e}", path.display()))
}

/// The image files a path names: the file itself, or a folder's PNG, JPEG
/// and YUV files in name order.
pub fn png_files(path: &Path) -> Result<Vec<PathBuf>, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if meta.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    let entries = std::fs::read_dir(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let ext = p.extension().and_then(|x| x.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
            p.is_file() && IMAGE_FILE_EXTENSIONS.contains(&ext.as_str())
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!("{} holds no .png, .jpg or .yuv files", path.display()));
    }
    Ok(files)
}

/// A log's camera frames.
pub struct LogFrames {
    reader: LogReader,
    channel: usize,
    pub topic: String,
    pub count: usize,
    /// Every camera channel's topic in the log.
    pub topics: Vec<String>,
}

impl LogFrames {
    /// Opens `path` and finds its camera channel; why not, when it has none.
    pub fn open(path: &Path) -> Result<Self, String> {
        Self::open_preferring(path, "")
    }

    /// As [`LogFrames::open`], taking the first camera channel whose topic
    /// contains `preferred` when there is one (`robot1/top`).
    pub fn open_preferring(path: &Path, preferred: &str) -> Result<Self, String> {
        let reader = LogReader::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let foreign = reader.foreign_channels();
        let is_camera = |t: &str| t.trim_start_matches('/').starts_with(CAMERA_TOPIC_PREFIX);
        let topics: Vec<String> = foreign.iter().filter(|c| is_camera(&c.topic)).map(|c| c.topic.clone()).collect();
        let wanted = foreign.iter().position(|c| is_camera(&c.topic) && c.topic.contains(preferred));
        let Some(channel) = wanted.or_else(|| foreign.iter().position(|c| is_camera(&c.topic))) else {
            let others: Vec<String> = foreign.iter().map(|c| c.topic.clone()).collect();
            let also =
                if others.is_empty() { String::new() } else { format!(" (other channels: {})", others.join(", ")) };
            return Err(format!(
                "{} has no camera-frame channel: no topic starts with \"{CAMERA_TOPIC_PREFIX}\"{also}",
                path.display()
            ));
        };
        let topic = foreign[channel].topic.clone();
        let count = reader.foreign_times(channel).len();
        if count == 0 {
            return Err(format!("{}: channel {topic} holds no frames", path.display()));
        }
        Ok(Self { reader, channel, topic, count, topics })
    }

    pub fn frame(&mut self, i: usize) -> Result<CameraImage, String> {
        self.frame_at(i).map(|(img, _)| img)
    }

    /// Frame `i` and its log time, ns.
    pub fn frame_at(&mut self, i: usize) -> Result<(CameraImage, u64), String> {
        let message = self
            .reader
            .foreign_message(self.channel, i)
            .map_err(|e| e.to_string())?
            .ok_or_else(|| format!("no frame {i} in {}", self.topic))?;
        let img = decode_image(&message.data).map_err(|e| format!("{} frame {}: {e}", self.topic, i + 1))?;
        Ok((img, message.log_time_ns))
    }
}

/// What the simulated robot's camera looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimScene {
    /// The chessboard of the thesis' setup (Fig. 5.8), its corners detected.
    Chessboard,
    /// The field lines, from the panel's field pose.
    Field,
}

/// The simulated robot: hidden offsets, its head poses before the board,
/// what it detected in each and the frames it grabbed.
pub struct SimulatedRobot {
    pub seed: u64,
    pub scenario: CalibrationScenario,
    /// Per camera (top, bottom): the truth the panel must find.
    pub hidden: [CameraCalibration; 2],
    /// Per camera: one view per head pose, with the detected corners.
    pub views: [Vec<CalibrationView>; 2],
    /// Per camera and view: the neck's [yaw, pitch], as the agent reads it.
    pub necks: [Vec<[f64; 2]>; 2],
    truth: CameraParams,
    colours: RenderColours,
}

fn index(camera: CameraId) -> usize {
    match camera {
        CameraId::Top => 0,
        CameraId::Bottom => 1,
    }
}

impl SimulatedRobot {
    pub fn new(model: &BodyModel, nominal: &CameraParams, seed: u64) -> Result<Self, String> {
        let scenario = CalibrationScenario::builtin();
        let hidden = hidden_calibration(&scenario, seed);
        let mut truth = nominal.clone();
        truth.top.calibration = hidden[0];
        truth.bottom.calibration = hidden[1];
        // The same noise stream as `touchline calibrate --sim`.
        let mut rng = SimRng::seeded(seed).fork(1);
        let mut views: [Vec<CalibrationView>; 2] = Default::default();
        let mut necks: [Vec<[f64; 2]>; 2] = Default::default();
        let [yaw, pitch] = neck_joints(model).map_err(|e| e.to_string())?;
        for camera in CameraId::ALL {
            let v = chessboard_views(&scenario, model, camera, truth.camera(camera), &mut rng)
                .map_err(|e| e.to_string())?;
            necks[index(camera)] =
                v.iter().map(|v| [v.joints.get(yaw).unwrap_or(0.0), v.joints.get(pitch).unwrap_or(0.0)]).collect();
            views[index(camera)] = v;
        }
        Ok(Self { seed, scenario, hidden, views, necks, truth, colours: RenderColours::builtin() })
    }

    pub fn hidden(&self, camera: CameraId) -> CameraCalibration {
        self.hidden[index(camera)]
    }

    pub fn views(&self, camera: CameraId) -> &[CalibrationView] {
        &self.views[index(camera)]
    }

    pub fn neck(&self, camera: CameraId, frame: usize) -> Option<[f64; 2]> {
        self.necks[index(camera)].get(frame).copied()
    }

    /// The true camera and its pose in view `frame`.
    pub fn true_view(
        &self,
        model: &BodyModel,
        camera: CameraId,
        frame: usize,
    ) -> Result<(Projector, CameraPose), String> {
        Ok((Projector::new(self.truth.camera(camera)), self.true_pose(model, camera, frame)?))
    }

    /// The camera's true pose in view `frame`.
    fn true_pose(&self, model: &BodyModel, camera: CameraId, frame: usize) -> Result<CameraPose, String> {
        let view = self.views(camera).get(frame).ok_or_else(|| format!("no frame {}", frame + 1))?;
        let body = touchline_agent::humanoid::kinematics::forward_kinematics(model, &view.joints)
            .map_err(|e| e.to_string())?;
        let calibration = self.hidden(camera);
        let input = CameraPoseInput { model, body: &body, camera, calibration: &calibration, imu: view.imu };
        extract_camera_pose(input).map_err(|e| e.to_string())
    }

    /// The frame the true camera grabs in view `frame`.
    pub fn frame(
        &self,
        model: &BodyModel,
        camera: CameraId,
        frame: usize,
        scene: SimScene,
        league: &LeagueProfile,
        field_pose: Pose2,
    ) -> Result<CameraImage, String> {
        let pose = self.true_pose(model, camera, frame)?;
        let config: &CameraConfig = self.truth.camera(camera);
        let projector = Projector::new(config);
        let ground = match scene {
            SimScene::Chessboard => GroundScene::Chessboard(&self.scenario.board),
            SimScene::Field => GroundScene::Field { profile: league, robot: field_pose },
        };
        Ok(render(&projector, &pose, ground, &self.colours))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;
    use touchline_net::log::writer::{LogWriter, WriterOptions};

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("touchline-calpanel-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn png(width: u32, height: u32, shade: u8) -> Vec<u8> {
        let img = image::RgbImage::from_pixel(width, height, image::Rgb([shade, 0, 255 - shade]));
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Png).unwrap();
        out.into_inner()
    }

    /// A log with a foreign channel `topic` holding `frames` PNG frames.
    fn log_with(path: &Path, topic: &str, frames: usize) {
        let file = std::fs::File::create(path).unwrap();
        let mut w =
            LogWriter::new(std::io::BufWriter::new(file), WriterOptions { zstd_level: 1, chunk_bytes: 1 << 16 })
                .unwrap();
        let channel = mcap::Channel {
            id: 0,
            topic: topic.into(),
            schema: None,
            message_encoding: "png".into(),
            metadata: BTreeMap::new(),
        };
        let id = w.add_foreign_channel(&channel).unwrap();
        for i in 0..frames {
            let t = 1_000_000_000 * (i as u64 + 1);
            w.write_foreign(id, t, t, &png(8, 6, 40 * i as u8)).unwrap();
        }
        w.finish().unwrap();
    }

    #[test]
    fn a_folder_gives_its_pngs_in_order_and_they_decode() {
        let dir = scratch("folder");
        std::fs::write(dir.join("b.png"), png(4, 3, 10)).unwrap();
        std::fs::write(dir.join("a.PNG"), png(4, 3, 200)).unwrap();
        std::fs::write(dir.join("notes.txt"), "x").unwrap();
        let files = png_files(&dir).unwrap();
        assert_eq!(files, vec![dir.join("a.PNG"), dir.join("b.png")]);
        let img = decode_png(&std::fs::read(&files[0]).unwrap()).unwrap();
        assert_eq!((img.width, img.height), (4, 3));
        assert_eq!(img.pixel(1, 1), Some([200, 0, 55]));
        assert!(decode_png(b"GIF89a").unwrap_err().contains("not a PNG"));
        std::fs::remove_file(dir.join("a.PNG")).unwrap();
        std::fs::remove_file(dir.join("b.png")).unwrap();
        assert!(png_files(&dir).unwrap_err().contains("no .png"));
        assert!(png_files(&dir.join("missing")).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_logs_camera_channel_is_read_and_its_absence_said() {
        let dir = scratch("log");
        let with = dir.join("camera.mcap");
        log_with(&with, "camera/robot1", 3);
        let mut frames = LogFrames::open(&with).unwrap();
        assert_eq!((frames.count, frames.topic.as_str()), (3, "camera/robot1"));
        assert_eq!(frames.frame(2).unwrap().pixel(0, 0), Some([80, 0, 175]));
        assert!(frames.frame(3).is_err());
        let without = dir.join("other.mcap");
        log_with(&without, "lidar/robot1", 2);
        let e = LogFrames::open(&without).err().unwrap();
        assert!(e.contains("no camera-frame channel") && e.contains("lidar/robot1"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn jpeg_files_and_compressed_image_messages_decode() {
        use prost::Message as _;
        let mut jpeg = std::io::Cursor::new(Vec::new());
        image::RgbImage::from_pixel(8, 6, image::Rgb([20, 200, 40]))
            .write_to(&mut jpeg, image::ImageFormat::Jpeg)
            .unwrap();
        let jpeg = jpeg.into_inner();
        let img = decode_image(&jpeg).unwrap();
        let [r, g, b] = img.pixel(3, 3).unwrap();
        assert!(g > 180 && r < 50 && b < 70, "{r} {g} {b}");
        let wrapped =
            CompressedImage { timestamp: None, data: png(4, 3, 40), format: "png".into(), frame_id: "c".into() };
        assert_eq!(decode_image(&wrapped.encode_to_vec()).unwrap().pixel(0, 0), Some([40, 0, 215]));
        let raw = CompressedImage { timestamp: None, data: vec![1, 2], format: "raw".into(), frame_id: String::new() };
        assert!(decode_image(&raw.encode_to_vec()).unwrap_err().contains("raw"));
    }

    #[test]
    fn the_simulated_robot_sees_the_board_in_every_view() {
        let model = BodyModel::builtin_nao();
        let robot = SimulatedRobot::new(&model, &CameraParams::builtin(), 3).unwrap();
        let league = LeagueProfile::from_toml(crate::setup::BUILTIN_LEAGUE, "msl.toml").unwrap();
        for camera in CameraId::ALL {
            assert_eq!(robot.views(camera).len(), robot.necks[index(camera)].len());
            assert!(robot.views(camera).iter().all(|v| v.points.len() > 50));
            let img = robot.frame(&model, camera, 0, SimScene::Chessboard, &league, Pose2::new(0.0, 0.0, 0.0)).unwrap();
            let dark = RenderColours::builtin().board_dark;
            assert!(img.rgb.chunks(3).filter(|c| *c == dark).count() > 1000, "{camera:?}: the board shows");
        }
        assert_ne!(robot.hidden(CameraId::Top), robot.hidden(CameraId::Bottom));
        assert!(
            robot.frame(&model, CameraId::Top, 99, SimScene::Chessboard, &league, Pose2::new(0.0, 0.0, 0.0)).is_err()
        );
    }
}
