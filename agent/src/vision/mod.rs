//! The humanoid's vision process on camera images (thesis §3.2.2.3, §4.1,
//! §4.3.3): colour classification through a look-up table, the horizon and
//! the field boundary, scanlines, transitions to line and obstacle points,
//! ball blobs by Algorithm 1, and goal posts. One stage a file; the whole
//! process is [`vision_pipeline::Vision`]. Pure: an image and a camera pose
//! in, pixel percepts out, so the same code runs on the robot, in the
//! simulator, on image files and in the station's viewers.

pub mod auto_colour_table;
pub mod ball_blobs;
pub mod body_mask;
pub mod classified_image;
pub mod colour_table;
pub mod field_boundary;
pub mod goal_posts;
pub mod label_score;
pub mod line_transitions;
pub mod obstacle_transitions;
pub mod overlay;
pub mod scanlines;
pub mod vision_pipeline;
pub mod yuv_image;
