//! What the colour calibration panel (NaoCalib) and the robot's-eye viewer
//! (NaoViewer) of thesis §3.2.2.3 (Fig. 3.15) share: their settings
//! (`assets/station/colour_calibration.toml`), frames as YUV images from
//! any source ([`ImageFeed`]), the classified "index image" in false colour
//! through a [`ColourTable`], egui textures of both, an image drawn to fit
//! with its pixel mapping, and the field's lines projected from a pose.

mod image_feed;

pub use image_feed::{FeedFrame, FeedKind, ImageFeed, RECENT_VISION_IMAGES, RECENT_VISION_LOGS};

use egui::{Color32, Rect, Response, Sense, TextureHandle, TextureId, Ui, Vec2, pos2};
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Point2, Pose2};
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::ground_overlay::project_segment;
use touchline_agent::humanoid::projection::{Pixel, Projector};
use touchline_agent::league::{LeagueProfile, LineFeature};
use touchline_agent::vision::colour_table::{ColourClass, ColourTable};
use touchline_agent::vision::yuv_image::YuvImage;
use touchline_sim::sensors::camera_render::CameraImage;
use touchline_widgets::camera_view::ImageToScreen;

/// `[class_colours]`: how the classified image shows each class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassColours {
    pub field: [u8; 3],
    pub line: [u8; 3],
    pub ball: [u8; 3],
    pub robot: [u8; 3],
    pub goal: [u8; 3],
    pub unclassified: [u8; 3],
    /// The class drawn for a colour of several: the first it holds.
    pub precedence: Vec<ColourClass>,
}

impl ClassColours {
    pub fn of(&self, class: ColourClass) -> [u8; 3] {
        match class {
            ColourClass::Field => self.field,
            ColourClass::Line => self.line,
            ColourClass::Ball => self.ball,
            ColourClass::Robot => self.robot,
            ColourClass::Goal => self.goal,
        }
    }

    pub fn colour32(&self, class: ColourClass) -> Color32 {
        let [r, g, b] = self.of(class);
        Color32::from_rgb(r, g, b)
    }
}

/// `[calibration]`: the colour calibration panel's brush, undo and files.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSettings {
    /// Table steps around a clicked colour, per channel.
    pub brush_radius: u8,
    pub max_brush_radius: u8,
    pub lasso_radius: u8,
    pub undo_depth: usize,
    /// Under the user's config folder.
    pub tables_folder: String,
    pub default_robot: u8,
    pub default_venue: String,
}

/// `[source]`: where the frames come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceSettings {
    pub sim_seed: u64,
    /// [x, y, heading]: m, m, rad.
    pub field_pose: [f64; 3],
    /// The ball, robot frame, m.
    pub sim_ball: [f64; 2],
    /// The other team's robots, field poses [x, y, heading].
    pub sim_opponents: Vec<[f64; 3]>,
    /// s.
    pub frame_period: f64,
    pub arc_segments: u32,
}

/// `[robot_eye]`: the viewer's inset and markers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotEyeSettings {
    /// m.
    pub inset_range: f64,
    /// points.
    pub inset_size: f32,
    pub scanline_alpha: u8,
    /// points.
    pub point_radius: f32,
    /// s.
    pub image_log_period: f64,
}

/// `assets/station/colour_calibration.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VisionPanelParams {
    pub class_colours: ClassColours,
    pub calibration: CalibrationSettings,
    pub source: SourceSettings,
    pub robot_eye: RobotEyeSettings,
}

impl VisionPanelParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let c = &p.calibration;
        if c.brush_radius > c.max_brush_radius {
            return Err(invalid(source_name, "brush_radius must not exceed max_brush_radius"));
        }
        if c.undo_depth == 0 || c.tables_folder.trim().is_empty() {
            return Err(invalid(source_name, "undo_depth must be at least 1 and tables_folder given"));
        }
        let s = &p.source;
        if !(s.frame_period.is_finite() && s.frame_period > 0.0) || s.arc_segments == 0 {
            return Err(invalid(source_name, "frame_period must be positive and arc_segments at least 1"));
        }
        if s.field_pose.iter().any(|v| !v.is_finite()) {
            return Err(invalid(source_name, "field_pose must be finite"));
        }
        let r = &p.robot_eye;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(positive(r.inset_range) && positive(r.image_log_period) && positive(f64::from(r.inset_size))) {
            return Err(invalid(source_name, "inset_range, inset_size and image_log_period must be positive"));
        }
        let mut seen = p.class_colours.precedence.clone();
        seen.sort();
        seen.dedup();
        if seen != ColourClass::ALL {
            return Err(invalid(source_name, "precedence must name each of the five classes once"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(
            include_str!("../../../../assets/station/colour_calibration.toml"),
            "assets/station/colour_calibration.toml",
        )
        .expect("the built-in colour calibration file is valid")
    }
}

/// A decoded RGB frame as YUV 4:2:2; an odd last column is dropped (two
/// pixels share their chroma).
pub fn yuv_from_camera_image(img: &CameraImage) -> Result<YuvImage, String> {
    let even = img.width & !1;
    if even == img.width {
        return YuvImage::from_rgb(img.width, img.height, &img.rgb).map_err(|e| e.to_string());
    }
    let row = img.width as usize * 3;
    let keep = even as usize * 3;
    let rgb: Vec<u8> = img.rgb.chunks_exact(row).flat_map(|r| r[..keep].iter().copied()).collect();
    YuvImage::from_rgb(even, img.height, &rgb).map_err(|e| e.to_string())
}

/// How many of an image's pixels hold each class (in [`ColourClass::ALL`]'s
/// order), and how many hold none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ClassShares {
    pub pixels: [usize; 5],
    pub unclassified: usize,
    pub total: usize,
}

impl ClassShares {
    /// The share of the image's pixels in `class`, 0–1.
    pub fn share(&self, class: ColourClass) -> f64 {
        self.pixels[class as usize] as f64 / self.total.max(1) as f64
    }
}

/// The index image of Fig. 3.15 b: each pixel in its class's colour (the
/// first of `colours.precedence` it holds), packed RGB, and the shares.
pub fn classify_image(image: &YuvImage, table: &ColourTable, colours: &ClassColours) -> (Vec<u8>, ClassShares) {
    let mut rgb = Vec::with_capacity(image.width() as usize * image.height() as usize * 3);
    let mut shares = ClassShares { total: image.width() as usize * image.height() as usize, ..Default::default() };
    // One colour per class set, worked out once.
    let palette: Vec<[u8; 3]> = (0u8..32)
        .map(|bits| {
            let set = touchline_agent::vision::colour_table::ClassSet(bits);
            colours.precedence.iter().find(|c| set.has(**c)).map_or(colours.unclassified, |c| colours.of(*c))
        })
        .collect();
    for q in image.yuyv().chunks_exact(4) {
        for y in [q[0], q[2]] {
            let set = table.classify([y, q[1], q[3]]);
            if set.0 == 0 {
                shares.unclassified += 1;
            }
            for c in ColourClass::ALL {
                if set.has(c) {
                    shares.pixels[c as usize] += 1;
                }
            }
            rgb.extend(palette[usize::from(set.0 & 31)]);
        }
    }
    (rgb, shares)
}

/// The first table from an image itself (the vision's automatic table,
/// `assets/vision/auto_colour_table.toml`), and what it found.
pub fn automatic_table(image: &YuvImage) -> (ColourTable, String) {
    use touchline_agent::vision::auto_colour_table::{AutoColourParams, auto_colour_table};
    let auto = auto_colour_table(image, &AutoColourParams::builtin());
    let how = if auto.green.is_some() {
        "automatic table from this image: its green found".to_string()
    } else {
        "automatic table from this image: no dominant green found".to_string()
    };
    (auto.table, how)
}

/// An egui texture of packed RGB.
pub fn rgb_texture(ctx: &egui::Context, name: &str, size: [u32; 2], rgb: &[u8]) -> TextureHandle {
    let colour = egui::ColorImage::from_rgb([size[0] as usize, size[1] as usize], rgb);
    ctx.load_texture(name, colour, egui::TextureOptions::NEAREST)
}

/// An egui texture of a YUV frame, as the eye sees it.
pub fn yuv_texture(ctx: &egui::Context, name: &str, image: &YuvImage) -> TextureHandle {
    rgb_texture(ctx, name, [image.width(), image.height()], &image.to_rgb())
}

/// Draws `texture` (a dark rect without one) fitted into `size`, with the
/// accessible `label`, sensing `sense`. Returns the response and the mapping.
pub fn show_image(
    ui: &mut Ui,
    label: &str,
    texture: Option<TextureId>,
    image_size: [u32; 2],
    size: Vec2,
    sense: Sense,
) -> (Response, ImageToScreen) {
    let (area, response) = ui.allocate_exact_size(size, sense);
    let l = label.to_owned();
    response.widget_info(move || egui::WidgetInfo::labeled(egui::Role::Image, true, &l));
    let t = ImageToScreen::fit(area, image_size);
    let painter = ui.painter_at(t.rect);
    match texture {
        Some(id) => {
            painter.image(id, t.rect, Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)), Color32::WHITE);
        }
        None => {
            painter.rect_filled(t.rect, 0.0, Color32::from_gray(20));
        }
    }
    (response, t)
}

/// The image pixel under a screen point, when it lies on the image.
pub fn screen_to_pixel(t: &ImageToScreen, pos: egui::Pos2, image_size: [u32; 2]) -> Option<[u32; 2]> {
    if t.scale <= 0.0 || !t.rect.contains(pos) {
        return None;
    }
    let u = ((pos.x - t.rect.min.x) / t.scale).floor();
    let v = ((pos.y - t.rect.min.y) / t.scale).floor();
    let (u, v) = (u.max(0.0) as u32, v.max(0.0) as u32);
    (u < image_size[0] && v < image_size[1]).then_some([u, v])
}

/// The field's lines seen by a robot at `robot` on `league`'s field, in
/// pixels (as the calibration panel's overlay; arcs in `arc_segments` pieces).
pub fn field_line_pixels(
    projector: &Projector,
    pose: &CameraPose,
    league: &LeagueProfile,
    robot: Pose2,
    arc_segments: u32,
    min_depth: f64,
) -> Vec<[Pixel; 2]> {
    field_segments(league, arc_segments)
        .into_iter()
        .filter_map(|[a, b]| project_segment(projector, pose, robot.to_robot(a), robot.to_robot(b), min_depth))
        .collect()
}

/// The field's lines as straight ground segments, arcs cut in `arc_segments` pieces.
pub fn field_segments(league: &LeagueProfile, arc_segments: u32) -> Vec<[Point2<touchline_agent::frames::Field>; 2]> {
    let mut out = Vec::new();
    for f in league.line_features() {
        match f {
            LineFeature::Segment { a, b } => out.push([a, b]),
            LineFeature::Arc { centre, radius, start, sweep } => {
                let n = arc_segments.max(1);
                let at = |k: u32| {
                    let t = start + sweep * f64::from(k) / f64::from(n);
                    Point2::new(centre.x + radius * t.cos(), centre.y + radius * t.sin())
                };
                out.extend((0..n).map(|k| [at(k), at(k + 1)]));
            }
        }
    }
    out
}

/// Frames a panel's harness runs before use, so that sizes settle.
const SETTLE_FRAMES: usize = 4;

/// A harness showing one vision panel alone at `size` points, in the dark
/// theme, drawn by `show`: GUI tests and `touchline render`.
pub fn panel_harness<P: 'static>(
    panel: P,
    size: (u32, u32),
    show: fn(&mut P, &mut Ui),
) -> egui_kittest::Harness<'static, P> {
    let mut harness =
        egui_kittest::Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).wgpu().build_ui_state(
            move |ui, panel: &mut P| {
                egui::CentralPanel::default_margins().show(ui, |ui| show(panel, ui));
            },
            panel,
        );
    harness.ctx.set_theme(egui::Theme::Dark);
    harness.run_steps(SETTLE_FRAMES);
    harness
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::vision::yuv_image::rgb_to_yuv;

    #[test]
    fn the_classified_image_counts_and_colours_by_precedence() {
        let p = VisionPanelParams::builtin();
        let green = [30u8, 160, 40];
        let white = [250u8, 250, 250];
        let mut rgb = Vec::new();
        for i in 0..8 {
            rgb.extend(if i < 6 { green } else { white });
        }
        let img = yuv_from_camera_image(&CameraImage { width: 4, height: 2, rgb }).unwrap();
        let mut table = ColourTable::empty();
        table.paint(rgb_to_yuv(green), ColourClass::Field, 1, true);
        let (out, shares) = classify_image(&img, &table, &p.class_colours);
        assert_eq!((shares.pixels[0], shares.unclassified, shares.total), (6, 2, 8));
        assert!((shares.share(ColourClass::Field) - 0.75).abs() < 1e-12);
        assert_eq!(&out[..3], &p.class_colours.field);
        assert_eq!(&out[21..24], &p.class_colours.unclassified);
        // A colour of two classes shows the one that comes first.
        table.paint(rgb_to_yuv(green), ColourClass::Ball, 0, true);
        let (out, _) = classify_image(&img, &table, &p.class_colours);
        assert_eq!(&out[..3], &p.class_colours.ball);
    }

    #[test]
    fn an_odd_width_loses_its_last_column_and_pixels_map_back() {
        let img = CameraImage { width: 3, height: 1, rgb: vec![255, 0, 0, 0, 255, 0, 0, 0, 255] };
        let yuv = yuv_from_camera_image(&img).unwrap();
        assert_eq!((yuv.width(), yuv.height()), (2, 1));
        let t = ImageToScreen::fit(Rect::from_min_size(pos2(0.0, 0.0), egui::vec2(64.0, 48.0)), [640, 480]);
        assert_eq!(screen_to_pixel(&t, pos2(32.0, 24.0), [640, 480]), Some([320, 240]));
        assert_eq!(screen_to_pixel(&t, pos2(70.0, 24.0), [640, 480]), None);
    }

    #[test]
    fn bad_settings_are_refused() {
        let text = include_str!("../../../../assets/station/colour_calibration.toml");
        let bad = text.replace("brush_radius = 1", "brush_radius = 9");
        assert!(VisionPanelParams::from_toml(&bad, "c.toml").unwrap_err().message.contains("brush_radius"));
        let bad = text.replace("\"ball\", \"line\"", "\"ball\", \"ball\"");
        assert!(VisionPanelParams::from_toml(&bad, "c.toml").unwrap_err().message.contains("precedence"));
    }
}
