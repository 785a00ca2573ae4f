//! Scenarios and figures: the set-ups that measure one algorithm against
//! ground truth, each after a thesis figure or tool: kidnap (§4.4), lob and
//! frontal-camera fits (§4.3.3, §6.1.4), velocity step (Fig. 4.12), pose
//! synchronization (§5.2.2.2), projection error and hidden offsets (§5.2.1),
//! camera calibration, the sonar lab (§4.6), the mov2d sweep (§4.7), kick
//! calibration (§6.1.5), slot accuracy (§6.2.1), the perception figures and
//! the comparison of the two localization methods.

pub mod camera_calibration_scenario;
pub mod frontal_camera_fit;
pub mod hidden_offsets;
pub mod kick_calibration;
pub mod kidnap;
pub mod lob_scenario;
pub mod localization_comparison;
pub mod mov2d_sweep;
pub mod perception_figures;
pub mod pose_sync;
pub mod projection_error;
pub mod slot_accuracy;
pub mod sonar_lab;
pub mod velocity_step;
