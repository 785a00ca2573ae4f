//! The vision process, stage by stage (thesis §4.1's order): classify,
//! bound the field, scan, find transitions, find the ball, find the posts.
//! Its output is the [`VisionFrame`] the SPL agent reads, plus what the
//! robot's-eye viewer draws.

use crate::humanoid::body_model::CameraId;
use crate::humanoid::camera_pose::CameraPose;
use crate::humanoid::projection::{Pixel, Projector};
use crate::humanoid::vision_frame::VisionFrame;
use crate::vision::colour_table::ColourTable;
use crate::vision::yuv_image::YuvImage;
use serde::Serialize;

/// Where the camera looked from, when it is known (on a robot it always is;
/// an image file from a stranger has none).
#[derive(Clone, Copy, Debug)]
pub struct CameraView<'a> {
    pub projector: &'a Projector,
    pub pose: &'a CameraPose,
}

/// One frame to process.
#[derive(Clone, Copy, Debug)]
pub struct VisionInput<'a> {
    pub image: &'a YuvImage,
    pub table: &'a ColourTable,
    pub camera: CameraId,
    pub view: Option<CameraView<'a>>,
    /// When the image was grabbed, agent time, s.
    pub capture_time: f64,
}

/// The ball as seen: its centre and radius in the image, px.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BallPixel {
    pub u: f64,
    pub v: f64,
    pub radius: f64,
}

/// One scanline as scanned: from `start` to `end`, px.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ScanSegment {
    pub start: Pixel,
    pub end: Pixel,
}

/// Everything one frame gave: the percepts and what led to them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VisionResult {
    /// The percepts, as the agent reads them.
    pub frame: VisionFrame,
    /// The ball's centre and radius (the frame's `ball` is its ground contact).
    pub ball: Option<BallPixel>,
    /// Points where green meets an obstacle, px.
    pub obstacle_pixels: Vec<Pixel>,
    /// The field's upper border across the image, left to right, px.
    pub field_boundary: Vec<Pixel>,
    /// Two points on the horizon from the camera pose, when it is known.
    pub horizon: Option<[Pixel; 2]>,
    /// The scanlines that were read.
    pub scanlines: Vec<ScanSegment>,
}

/// The vision process with its parameters and scratch buffers.
#[derive(Clone, Debug, Default)]
pub struct Vision {}

impl Vision {
    pub fn new() -> Self {
        Self {}
    }

    /// Runs every stage on one frame.
    pub fn process(&mut self, input: VisionInput<'_>) -> VisionResult {
        VisionResult {
            frame: VisionFrame {
                camera: input.camera,
                capture_time: input.capture_time,
                line_pixels: Vec::new(),
                ball: None,
                posts: Vec::new(),
            },
            ball: None,
            obstacle_pixels: Vec::new(),
            field_boundary: Vec::new(),
            horizon: None,
            scanlines: Vec::new(),
        }
    }
}
