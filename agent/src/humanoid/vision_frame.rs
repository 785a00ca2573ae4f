//! What the humanoid's vision process hands the agent for one camera frame
//! (thesis §5.1 and §5.2: vision finds the objects of interest and gives
//! their *pixel* coordinates; the agent projects them to the ground itself).
//! Each frame carries the time it was captured, so that the agent can find
//! the camera pose of that instant in its pose history (Algorithm 10).

use crate::humanoid::body_model::CameraId;
use crate::humanoid::projection::Pixel;
use serde::Serialize;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VisionFrame {
    pub camera: CameraId,
    /// When the image was grabbed, agent time, s.
    pub capture_time: f64,
    /// Points on white field lines.
    pub line_pixels: Vec<Pixel>,
    /// The ball's ground contact.
    pub ball: Option<Pixel>,
    /// Goal posts' feet (both goals look alike).
    pub posts: Vec<Pixel>,
}
