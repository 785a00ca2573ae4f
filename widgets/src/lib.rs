//! Reusable egui widgets that draw `touchline-agent` types. They know
//! nothing of sockets or files: the app hands them the data to draw.

pub mod camera_view;
pub mod field_view;
pub mod file_dialog;
pub mod lob_view;
pub mod plot_frame;
pub mod robot_figure;
pub mod sonar_view;
pub mod team_table;
pub mod transform;

pub use field_view::{FIELD_VIEW_LABEL, FieldLayers, FieldScene, FieldStyle, FieldView, SceneRobot};
pub use robot_figure::{ROBOT_FIGURE_LABEL, RobotFigure, RobotFigureResponse};
pub use team_table::{STALE_AFTER_MS, TeamRow, TeamTable, TeamTableStyle, robot_label};
pub use transform::{FieldToScreen, FieldViewState};
