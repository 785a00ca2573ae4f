//! `touchline vision IMAGE... --json`: the JSON contract on a synthetic
//! camera image (a noisy green carpet with two white lines and an orange
//! ball, lit from above): the line points lie on the painted lines, the
//! ball is found, `--mask` scores and adds the summary line, `--draw`
//! writes the picture, and bad usage exits 2.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn touchline(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_touchline")).args(args).output().unwrap()
}

/// A fresh directory under the system's temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("touchline-vision-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const W: u32 = 640;
const H: u32 = 480;
const BALL: (f64, f64, f64) = (470.0, 380.0, 22.0);

/// Whether pixel (u, v) is on a painted line: a horizontal band at rows
/// 300..308 and a slanted one 8 px wide rising from (150, 479) to (300, 120).
fn on_line(u: u32, v: u32) -> bool {
    let slant_u = 150.0 + (479.0 - f64::from(v)) * 150.0 / 359.0;
    (300..308).contains(&v) || (v >= 120 && (f64::from(u) - slant_u).abs() < 4.0)
}

fn write_images(dir: &Path) -> (PathBuf, PathBuf) {
    let mut rgb = image::RgbImage::new(W, H);
    let mut mask = image::RgbImage::new(W, H);
    let mut seed: u32 = 12345;
    for v in 0..H {
        for u in 0..W {
            seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
            let noise = ((seed >> 16) % 21) as i32 - 10;
            let (du, dv) = (f64::from(u) + 0.5 - BALL.0, f64::from(v) + 0.5 - BALL.1);
            let (px, label) = if v < 80 {
                ([90, 90, 100], [45, 10, 199]) // the hall behind the field
            } else if du.hypot(dv) <= BALL.2 {
                let shade = (-dv * 1.5) as i32;
                ([(235 + shade / 2).clamp(0, 255), (110 + shade).clamp(0, 255), 20], [199, 92, 10])
            } else if on_line(u, v) {
                ([230, 235, 230], [70, 199, 10])
            } else {
                ([40, 140, 50], [245, 41, 5])
            };
            let px = px.map(|c| (c + noise).clamp(0, 255) as u8);
            rgb.put_pixel(u, v, image::Rgb(px));
            mask.put_pixel(u, v, image::Rgb(label.map(|c| c as u8)));
        }
    }
    let (image_path, mask_path) = (dir.join("carpet.png"), dir.join("carpet_mask.png"));
    rgb.save(&image_path).unwrap();
    mask.save(&mask_path).unwrap();
    (image_path, mask_path)
}

fn json_lines(out: &Output) -> Vec<Value> {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn points(v: &Value) -> Vec<[f64; 2]> {
    v.as_array().unwrap().iter().map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]).collect()
}

#[test]
fn line_points_lie_on_the_painted_lines_and_the_ball_is_found() {
    let dir = TempDir::new("lines");
    let (image_path, mask_path) = write_images(&dir.0);
    let img = image_path.to_str().unwrap();
    let lines = json_lines(&touchline(&["vision", img, "--json"]));
    assert_eq!(lines.len(), 1, "one line an image, no summary without --mask");
    let f = &lines[0];
    assert_eq!((f["width"].as_u64(), f["height"].as_u64()), (Some(640), Some(480)));
    assert_eq!(f["file"], img);
    assert!(f["ms"].as_f64().unwrap() >= 0.0);
    let pts = points(&f["line_points_px"]);
    assert!(pts.len() >= 40, "{} line points", pts.len());
    let near_line = |[u, v]: [f64; 2]| {
        let (u, v) = (u.floor() as i64, v.floor() as i64);
        (-2..=2).any(|d: i64| (-2..=2).any(|e: i64| on_line((u + d).max(0) as u32, (v + e).max(0) as u32)))
    };
    let off: Vec<_> = pts.iter().filter(|p| !near_line(**p)).collect();
    assert!(off.is_empty(), "points off the lines: {off:?}");
    // Both lines are found: the horizontal one and the slanted one crossing rows.
    assert!(pts.iter().any(|p| (300.0..308.0).contains(&p[1])));
    assert!(pts.iter().any(|p| p[1] < 250.0) && pts.iter().any(|p| p[1] > 350.0));
    let ball = f["ball_px"].as_array().expect("the ball is found");
    let (u, v, r) = (ball[0].as_f64().unwrap(), ball[1].as_f64().unwrap(), ball[2].as_f64().unwrap());
    assert!((u - BALL.0).abs() < 4.0 && (v - BALL.1).abs() < 4.0 && (r - BALL.2).abs() < 4.0, "{ball:?}");
    assert!(f["obstacle_points_px"].is_array() && f["posts_px"].is_array());

    // Scored against the mask and drawn.
    let draw = dir.0.join("drawn");
    let out =
        touchline(&["vision", img, "--mask", mask_path.to_str().unwrap(), "--draw", draw.to_str().unwrap(), "--json"]);
    let lines = json_lines(&out);
    assert_eq!(lines.len(), 2, "the image, then the summary");
    let score = &lines[0]["score"];
    assert!(score["precision"].as_f64().unwrap() >= 0.95, "{score}");
    assert!(score["coverage"].as_f64().unwrap() >= 0.6, "{score}");
    assert_eq!(score["points_scored"].as_u64().unwrap() as usize, pts.len());
    let summary = &lines[1]["summary"];
    assert_eq!(summary["images"], 1);
    assert_eq!(summary["precision"], score["precision"]);
    let drawn = image::open(draw.join("carpet.png")).unwrap().to_rgb8();
    assert_eq!(drawn.dimensions(), (W, H));
    let [u, v] = pts[0];
    assert_ne!(
        drawn.get_pixel(u as u32, v as u32),
        &image::open(&image_path).unwrap().to_rgb8().get_pixel(u as u32, v as u32).clone()
    );

    // The human-readable line.
    let text = touchline(&["vision", img]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("line points"));
}

#[test]
fn raw_yuv_frames_are_read_at_the_given_size_and_bad_usage_exits_2() {
    let dir = TempDir::new("usage");
    // A mid-grey 64 × 48 YUYV frame: no field, so no points.
    let raw = dir.0.join("grey.yuv");
    std::fs::write(&raw, [128u8; 64 * 48 * 2]).unwrap();
    let lines = json_lines(&touchline(&["vision", raw.to_str().unwrap(), "--size", "64x48", "--json"]));
    assert_eq!((lines[0]["width"].as_u64(), lines[0]["height"].as_u64()), (Some(64), Some(48)));
    assert!(lines[0]["line_points_px"].as_array().unwrap().is_empty());
    assert!(lines[0]["ball_px"].is_null());
    // The wrong size is a runtime failure that names the file.
    let out = touchline(&["vision", raw.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("grey.yuv"));
    for args in [
        &["vision"][..],
        &["vision", "a.png", "--mask", "m1.png", "--mask", "m2.png"],
        &["vision", "a.png", "--size", "big"],
        &["vision", "a.png", "--camera", "side"],
    ] {
        let out = touchline(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(!out.stderr.is_empty(), "{args:?}: a message on stderr");
    }
    let missing = touchline(&["vision", "/nonexistent/x.png"]);
    assert_eq!(missing.status.code(), Some(1));
}
