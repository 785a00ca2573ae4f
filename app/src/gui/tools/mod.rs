//! The tools that work on one robot or one experiment: the cursors, the
//! joint puppeteer, camera calibration, colour calibration and the robot's
//! eye, the sonar lab and the lob analyzer.

pub mod calibration_panel;
pub mod camera_images;
pub mod colour_calibration_panel;
pub mod cursor_panel;
pub mod lob_analyzer;
pub mod puppeteer_panel;
pub mod robot_eye_panel;
pub mod sonar_lab;
pub mod spl_cursor_panel;
