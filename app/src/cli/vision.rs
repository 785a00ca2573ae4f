//! `touchline vision IMAGE... [--camera top|bottom] [--colour-table FILE]
//! [--json]`: the NAO vision process (thesis §3.2.2.3, §4.1, §4.3.3;
//! `touchline_agent::vision`) on image files, with no camera pose. Each
//! image gives one line: its line, obstacle, ball and post pixels and the
//! milliseconds the vision took. Without `--colour-table` each image is
//! read through the automatic first table made from that image.
//!
//! Images: PNG, JPEG, or raw YUYV 4:2:2 (`.yuv`, `--size` gives its size).
//! `--mask FILE` (once per image, same order) scores the line points against
//! a hand-labelled mask (colours: `assets/vision/label_colours.toml`) and
//! adds `score` to each line; only then a last line gives the pooled
//! score, `{"summary": {...}}`. `--draw DIR` writes each image with the
//! detections drawn over it as `DIR/<name>.png`.

use crate::tools::ToolError;
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::vision::auto_colour_table::{AutoColourParams, auto_colour_table};
use touchline_agent::vision::colour_table::ColourTable;
use touchline_agent::vision::label_score::{LabelColours, LabelMask, LineScore, score_lines};
use touchline_agent::vision::overlay::{Canvas, DrawStyle, draw_result};
use touchline_agent::vision::vision_pipeline::{Vision, VisionInput, VisionResult};
use touchline_agent::vision::yuv_image::YuvImage;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CameraArg {
    Top,
    Bottom,
}

#[derive(Args, Debug)]
pub struct VisionArgs {
    /// The images: PNG, JPEG, or raw YUYV 4:2:2 (.yuv).
    #[arg(required = true, value_name = "IMAGE")]
    images: Vec<PathBuf>,
    /// Which NAO camera took them (its body mask).
    #[arg(long, value_enum, default_value = "top")]
    camera: CameraArg,
    /// A colour table (TOML, as the calibration tool saves it); otherwise
    /// the automatic first table made from each image.
    #[arg(long, value_name = "FILE")]
    colour_table: Option<PathBuf>,
    /// One JSON object per image (and the summary with --mask).
    #[arg(long)]
    json: bool,
    /// The size of raw .yuv images.
    #[arg(long, value_name = "WxH", default_value = "640x480")]
    size: String,
    /// A label mask per image, in the same order: scores the line points.
    #[arg(long = "mask", value_name = "FILE")]
    masks: Vec<PathBuf>,
    /// Write each image with its detections drawn over it to DIR/<name>.png.
    #[arg(long, value_name = "DIR")]
    draw: Option<PathBuf>,
}

/// One image's line of output.
#[derive(Serialize)]
pub struct ImageReport {
    pub file: String,
    pub width: u32,
    pub height: u32,
    pub line_points_px: Vec<[f64; 2]>,
    pub obstacle_points_px: Vec<[f64; 2]>,
    pub ball_px: Option<[f64; 3]>,
    pub posts_px: Vec<[f64; 2]>,
    pub ms: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub score: Option<ScoreReport>,
}

#[derive(Serialize)]
pub struct ScoreReport {
    pub precision: f64,
    pub coverage: f64,
    pub points_scored: usize,
    pub points_right: usize,
}

impl From<&LineScore> for ScoreReport {
    fn from(s: &LineScore) -> Self {
        Self {
            precision: s.precision,
            coverage: s.coverage,
            points_scored: s.points_scored,
            points_right: s.points_right,
        }
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), ToolError> {
    let bad = || ToolError::Usage(format!("--size {s:?}: expected WIDTHxHEIGHT, e.g. 640x480"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?))
}

fn runtime(what: String) -> ToolError {
    ToolError::Runtime(anyhow::anyhow!(what))
}

/// An image file as YUYV, with its RGB to draw on.
fn load(path: &Path, yuv_size: (u32, u32)) -> Result<(YuvImage, Vec<u8>), ToolError> {
    let is_yuv = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("yuv"));
    if is_yuv {
        let bytes = std::fs::read(path).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
        let img = YuvImage::from_yuyv(yuv_size.0, yuv_size.1, bytes)
            .map_err(|e| runtime(format!("{}: {e} (see --size)", path.display())))?;
        let rgb = img.to_rgb();
        return Ok((img, rgb));
    }
    let rgb = image::open(path).map_err(|e| runtime(format!("{}: {e}", path.display())))?.to_rgb8();
    let (w, h) = rgb.dimensions();
    let data = rgb.into_raw();
    let img = YuvImage::from_rgb(w, h, &data).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
    Ok((img, data))
}

fn load_mask(path: &Path, width: u32, height: u32, colours: &LabelColours) -> Result<LabelMask, ToolError> {
    let rgb = image::open(path).map_err(|e| runtime(format!("{}: {e}", path.display())))?.to_rgb8();
    if rgb.dimensions() != (width, height) {
        let (w, h) = rgb.dimensions();
        return Err(runtime(format!("{}: the mask is {w} × {h}, its image {width} × {height}", path.display())));
    }
    LabelMask::from_rgb(width, height, rgb.as_raw(), colours).map_err(|e| runtime(format!("{}: {e}", path.display())))
}

fn draw(
    dir: &Path,
    file: &Path,
    mut rgb: Vec<u8>,
    width: u32,
    height: u32,
    result: &VisionResult,
) -> Result<(), ToolError> {
    draw_result(&mut Canvas { rgb: &mut rgb, width, height }, result, &DrawStyle::builtin());
    std::fs::create_dir_all(dir).map_err(|e| runtime(format!("{}: {e}", dir.display())))?;
    let stem = file.file_stem().map_or_else(|| "image".into(), |s| s.to_string_lossy().into_owned());
    let out = dir.join(format!("{stem}.png"));
    let picture = image::RgbImage::from_raw(width, height, rgb).ok_or_else(|| runtime("drawing buffer".into()))?;
    picture.save(&out).map_err(|e| runtime(format!("{}: {e}", out.display())))
}

fn pairs(points: &[touchline_agent::humanoid::projection::Pixel]) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p.u, p.v]).collect()
}

fn text_line(r: &ImageReport) -> String {
    let ball = r.ball_px.map_or_else(|| "no ball".into(), |[u, v, rad]| format!("ball at ({u:.0}, {v:.0}) r {rad:.0}"));
    let score = r
        .score
        .as_ref()
        .map_or_else(String::new, |s| format!(", precision {:.3} coverage {:.3}", s.precision, s.coverage));
    format!(
        "{}: {} × {}, {} line points, {} obstacle points, {ball}, {} posts, {:.2} ms{score}",
        r.file,
        r.width,
        r.height,
        r.line_points_px.len(),
        r.obstacle_points_px.len(),
        r.posts_px.len(),
        r.ms
    )
}

/// Runs the command; returns the lines to print.
pub fn run(args: &VisionArgs) -> Result<Vec<String>, ToolError> {
    if !args.masks.is_empty() && args.masks.len() != args.images.len() {
        return Err(ToolError::Usage(format!(
            "--mask given {} times for {} images: give one per image, in the same order",
            args.masks.len(),
            args.images.len()
        )));
    }
    let size = parse_size(&args.size)?;
    let table = match &args.colour_table {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| runtime(format!("{}: {e}", path.display())))?;
            Some(ColourTable::from_toml(&text, &path.display().to_string())?.0)
        }
        None => None,
    };
    let camera = match args.camera {
        CameraArg::Top => CameraId::Top,
        CameraArg::Bottom => CameraId::Bottom,
    };
    let auto = AutoColourParams::builtin();
    let colours = LabelColours::builtin();
    let mut vision = Vision::new();
    let (mut lines, mut scores) = (Vec::new(), Vec::new());
    for (i, path) in args.images.iter().enumerate() {
        let (img, rgb) = load(path, size)?;
        let own;
        let table = match &table {
            Some(t) => t,
            None => {
                own = auto_colour_table(&img, &auto).table;
                &own
            }
        };
        let start = Instant::now();
        let result = vision.process(VisionInput { image: &img, table, camera, view: None, capture_time: 0.0 });
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let score = match args.masks.get(i) {
            Some(m) => {
                let mask = load_mask(m, img.width(), img.height(), &colours)?;
                let s = score_lines(&result.frame.line_pixels, &mask, &colours.score);
                scores.push(s);
                Some(ScoreReport::from(&s))
            }
            None => None,
        };
        if let Some(dir) = &args.draw {
            draw(dir, path, rgb, img.width(), img.height(), &result)?;
        }
        let report = ImageReport {
            file: path.display().to_string(),
            width: img.width(),
            height: img.height(),
            line_points_px: pairs(&result.frame.line_pixels),
            obstacle_points_px: pairs(&result.obstacle_pixels),
            ball_px: result.ball.map(|b| [b.u, b.v, b.radius]),
            posts_px: pairs(&result.frame.posts),
            ms,
            score,
        };
        lines.push(if args.json {
            serde_json::to_string(&report).map_err(|e| ToolError::Runtime(e.into()))?
        } else {
            text_line(&report)
        });
    }
    if !scores.is_empty() {
        let pooled = LineScore::pooled(&scores);
        lines.push(if args.json {
            serde_json::json!({"summary": {"precision": pooled.precision, "coverage": pooled.coverage, "images": scores.len()}})
                .to_string()
        } else {
            format!("pooled over {} images: precision {:.3} coverage {:.3}", scores.len(), pooled.precision, pooled.coverage)
        });
    }
    Ok(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_are_usage_errors() {
        assert_eq!(parse_size("640x480").unwrap(), (640, 480));
        assert_eq!(parse_size("320X240").unwrap(), (320, 240));
        assert!(matches!(parse_size("640"), Err(ToolError::Usage(_))));
        assert!(matches!(parse_size("ax4"), Err(ToolError::Usage(_))));
    }
}
