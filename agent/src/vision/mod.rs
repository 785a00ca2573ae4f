//! The humanoid's vision process on camera images (thesis §3.2.2.3, §4.1,
//! §4.3.3): colour classification through a look-up table, the horizon and
//! the field boundary, scanlines, transitions to line and obstacle points,
//! ball blobs by Algorithm 1, and goal posts. One stage a file; the whole
//! process is [`vision_pipeline::Vision`]. Pure: an image and a camera pose
//! in, pixel percepts out, so the same code runs on the robot, in the
//! simulator, on image files and in the station's viewers.

pub mod colour_table;
pub mod vision_pipeline;
pub mod yuv_image;
