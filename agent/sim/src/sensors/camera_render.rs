//! Synthetic camera frames for the calibration panel (issue 6): the image a
//! humanoid's camera would grab, rendered from its *true* pose and
//! calibration by sending each pixel's ray to the ground (the projection
//! model of thesis eq. 5.1–5.8) and colouring what it meets: the field's
//! lines on grass, or a chessboard lying on the ground as in the thesis'
//! calibration setup (Fig. 5.8). Rays above the horizon see the sky.
//! One sample at each pixel's centre, no lens blur or noise.

use crate::scenarios::camera_calibration_scenario::Chessboard;
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, parse_toml};
use touchline_agent::frames::{Point2, Pose2, Robot};
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::projection::{Pixel, Projector};
use touchline_agent::league::LeagueProfile;

/// `assets/sim/camera_render.toml`: sRGB colours.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderColours {
    pub sky: [u8; 3],
    pub grass: [u8; 3],
    pub line: [u8; 3],
    pub board_dark: [u8; 3],
    pub board_light: [u8; 3],
}

impl RenderColours {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        parse_toml(text, source_name)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/camera_render.toml"), "assets/sim/camera_render.toml")
            .expect("the built-in render colours are valid")
    }
}

/// What lies on the ground.
#[derive(Clone, Copy, Debug)]
pub enum GroundScene<'a> {
    /// The board's corners as the calibration scenario detects them, with a
    /// border of one square around them; the rest is grass.
    Chessboard(&'a Chessboard),
    /// The league's field lines, seen by a robot at `robot` on the field.
    Field { profile: &'a LeagueProfile, robot: Pose2 },
}

/// An 8-bit RGB image, rows from the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CameraImage {
    pub width: u32,
    pub height: u32,
    /// `width × height × 3` bytes.
    pub rgb: Vec<u8>,
}

impl CameraImage {
    /// The colour of pixel column `u`, row `v`; None outside the image.
    pub fn pixel(&self, u: u32, v: u32) -> Option<[u8; 3]> {
        if u >= self.width || v >= self.height {
            return None;
        }
        let i = 3 * (v as usize * self.width as usize + u as usize);
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }
}

/// Whether a ground point falls on a dark square, a light one, or off the board.
fn board_square(board: &Chessboard, p: Point2<Robot>) -> Option<bool> {
    let half = board.square * f64::from(board.columns.saturating_sub(1)) / 2.0;
    let i = ((p.x - board.first_row) / board.square).floor();
    let j = ((p.y + half) / board.square).floor();
    let (rows, columns) = (f64::from(board.rows), f64::from(board.columns));
    // Squares −1 … rows−1 along, −1 … columns−1 across: one square beyond the corners.
    if i < -1.0 || i > rows - 1.0 || j < -1.0 || j > columns - 1.0 {
        return None;
    }
    Some((i + j).rem_euclid(2.0) == 0.0)
}

/// Renders what `projector` (the true camera) sees from `pose` (its true pose).
pub fn render(
    projector: &Projector,
    pose: &CameraPose,
    scene: GroundScene<'_>,
    colours: &RenderColours,
) -> CameraImage {
    let [width, height] = projector.image_size();
    let features = match scene {
        GroundScene::Field { profile, .. } => profile.line_features(),
        GroundScene::Chessboard(_) => Vec::new(),
    };
    let mut rgb = Vec::with_capacity(width as usize * height as usize * 3);
    for v in 0..height {
        for u in 0..width {
            let centre = Pixel::new(f64::from(u) + 0.5, f64::from(v) + 0.5);
            let colour = match projector.pixel_to_ground(centre, pose) {
                Err(_) => colours.sky,
                Ok(ground) => match scene {
                    GroundScene::Chessboard(board) => match board_square(board, ground) {
                        Some(true) => colours.board_dark,
                        Some(false) => colours.board_light,
                        None => colours.grass,
                    },
                    GroundScene::Field { profile, robot } => {
                        let on_field = robot.to_field(ground);
                        if profile.distance_to_lines(&features, on_field) <= profile.field.line_width / 2.0 {
                            colours.line
                        } else {
                            colours.grass
                        }
                    }
                },
            };
            rgb.extend(colour);
        }
    }
    CameraImage { width, height, rgb }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::humanoid::projection::CameraParams;

    fn camera() -> (Projector, CameraPose) {
        let pr = Projector::new(&CameraParams::builtin().bottom);
        let pose = CameraPose { height: 0.477, position: Point2::new(0.05, 0.0), roll: 0.02, pitch: 0.69, yaw: 0.05 };
        (pr, pose)
    }

    fn colour_at(img: &CameraImage, p: Pixel) -> [u8; 3] {
        img.pixel(p.u.floor() as u32, p.v.floor() as u32).unwrap()
    }

    #[test]
    fn chessboard_squares_show_where_the_projection_puts_them() {
        let (pr, pose) = camera();
        let board = Chessboard { first_row: 0.311, square: 0.036, rows: 12, columns: 13 };
        let c = RenderColours::builtin();
        let img = render(&pr, &pose, GroundScene::Chessboard(&board), &c);
        assert_eq!(img.rgb.len(), 640 * 480 * 3);
        let mut checked = 0;
        for i in -1i32..12 {
            for j in -1i32..13 {
                // The centre of square (i, j), half a square off the corners.
                let x = 0.311 + 0.036 * (f64::from(i) + 0.5);
                let y = 0.036 * (f64::from(j) + 0.5) - 0.036 * 6.0;
                let Ok(px) = pr.ground_to_pixel(Point2::new(x, y), &pose) else { continue };
                if !pr.contains(px) || px.u >= 640.0 || px.v >= 480.0 {
                    continue;
                }
                let expected = if (i + j).rem_euclid(2) == 0 { c.board_dark } else { c.board_light };
                assert_eq!(colour_at(&img, px), expected, "square ({i}, {j}) at {px:?}");
                checked += 1;
            }
        }
        assert!(checked > 50, "{checked}");
        // Beyond the board: grass.
        let px = pr.ground_to_pixel(Point2::new(0.311 + 0.036 * 12.0 + 0.05, 0.0), &pose).unwrap();
        assert!(pr.contains(px), "{px:?}");
        assert_eq!(colour_at(&img, px), c.grass);
    }

    #[test]
    fn field_lines_and_sky_appear_where_they_should() {
        let profile =
            LeagueProfile::from_toml(include_str!("../../../../assets/leagues/msl.toml"), "msl.toml").unwrap();
        let pr = Projector::new(&CameraParams::builtin().top);
        // Nearly level: the horizon is in the image, the sky above it.
        let pose = CameraPose { height: 0.52, position: Point2::new(0.06, 0.0), roll: 0.0, pitch: 0.15, yaw: 0.0 };
        // One metre before the halfway line, facing the opponent goal.
        let robot = Pose2::new(-1.0, 0.5, 0.0);
        let c = RenderColours::builtin();
        let img = render(&pr, &pose, GroundScene::Field { profile: &profile, robot }, &c);
        assert_eq!(img.pixel(320, 0), Some(c.sky));
        // The halfway line is 1 m ahead of the robot centre.
        let on_line = pr.ground_to_pixel(Point2::new(1.0, 0.0), &pose).unwrap();
        assert_eq!(colour_at(&img, on_line), c.line, "{on_line:?}");
        let beside = pr.ground_to_pixel(Point2::new(1.3, 0.0), &pose).unwrap();
        assert_eq!(colour_at(&img, beside), c.grass, "{beside:?}");
        assert_eq!(img.pixel(640, 0), None);
    }
}
