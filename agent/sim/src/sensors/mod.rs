//! The sensor models the agents read (thesis §4.1, §4.3, §4.4, §5.2): the
//! omni camera's line points, border points and ball candidates with the
//! noise of eq. 4.3, the heading sensor with drift and disturbance, the
//! laser scanner of the lob analyzer, the goalkeeper's frontal camera and
//! depth sensor, and the humanoid's cameras, as detections or as rendered
//! YUV422 frames.

pub mod camera_image;
pub mod camera_image_params;
pub mod camera_render;
pub mod camera_scene;
pub mod camera_truth;
pub mod goalkeeper_sensors;
pub mod heading_sensor;
pub mod humanoid_proprioception;
pub mod humanoid_vision;
pub mod image_vision;
pub mod laser_scanner;
pub mod msl_sensors;
