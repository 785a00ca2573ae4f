//! `touchline --screenshot FILE`: the real basestation window photographs
//! itself once its source has been shown for a while, writes the picture as
//! PNG and closes, so a smoke test can check the whole window stack (winit,
//! wgpu, the X server) under Xvfb, not only the offscreen renderer.

use super::{BasestationApp, run_window};
use egui::ColorImage;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Where to write the window's picture, and how long to show the source first.
#[derive(Clone, Debug, PartialEq)]
pub struct ScreenshotRequest {
    pub out: PathBuf,
    /// Counted from the window's first frame.
    pub after: Duration,
}

impl ScreenshotRequest {
    /// A request for `out` after `after_s` seconds; the delay must be a
    /// non-negative number.
    pub fn new(out: PathBuf, after_s: f64) -> Result<Self, ScreenshotError> {
        if !(after_s.is_finite() && after_s >= 0.0) {
            return Err(ScreenshotError::Delay(after_s));
        }
        Ok(Self { out, after: Duration::from_secs_f64(after_s) })
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ScreenshotError {
    #[error("--screenshot-after must be a non-negative number of seconds, got {0}")]
    Delay(f64),
    #[error("cannot write the screenshot {}: {message}", .path.display())]
    Write { path: PathBuf, message: String },
    #[error("the window closed before its screenshot was taken")]
    NotTaken,
    #[error("the basestation window failed: {0}")]
    Window(String),
}

/// The window's picture once eframe has read it back, and what became of it.
type Slot<T> = Arc<Mutex<Option<T>>>;

enum Stage {
    /// Showing the source; the time of the first frame once there was one, s.
    Showing {
        since: Option<f64>,
    },
    Requested,
    Done,
}

/// Drives one screenshot from inside the app's frames: waits, asks eframe
/// for the next frame's pixels, writes them and closes the window.
pub(super) struct Photographer {
    request: ScreenshotRequest,
    stage: Stage,
    shot: Slot<Arc<ColorImage>>,
    outcome: Slot<Result<(), ScreenshotError>>,
}

impl Photographer {
    fn new(request: ScreenshotRequest) -> Self {
        Self { request, stage: Stage::Showing { since: None }, shot: Arc::default(), outcome: Arc::default() }
    }

    /// Called once per frame, after the basestation is drawn.
    pub(super) fn frame(&mut self, ctx: &egui::Context) {
        match &mut self.stage {
            Stage::Showing { since } => {
                let now = ctx.input(|i| i.time);
                let since = *since.get_or_insert(now);
                if now - since >= self.request.after.as_secs_f64() {
                    let (slot, waker) = (self.shot.clone(), ctx.clone());
                    ctx.request_screenshot(move |image| {
                        if let Ok(mut s) = slot.lock() {
                            *s = Some(image);
                        }
                        // The picture arrives between frames: make sure there is another.
                        waker.request_repaint();
                    });
                    self.stage = Stage::Requested;
                }
            }
            Stage::Requested => {
                let Some(image) = self.shot.lock().ok().and_then(|mut s| s.take()) else { return };
                let written = write_png(&image, &self.request.out);
                if let Ok(mut o) = self.outcome.lock() {
                    *o = Some(written);
                }
                self.stage = Stage::Done;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            Stage::Done => {}
        }
    }

    /// What the screenshot came to; `NotTaken` while there is none.
    fn outcome(slot: &Slot<Result<(), ScreenshotError>>) -> Result<(), ScreenshotError> {
        slot.lock().ok().and_then(|mut o| o.take()).unwrap_or(Err(ScreenshotError::NotTaken))
    }
}

/// Opens the basestation window on `source` like [`super::run_gui`], takes
/// the screenshot `request` asks for and closes. The source is dropped (its
/// threads joined, its shared memory removed) before this returns.
pub fn run_gui_with_screenshot(mut app: BasestationApp, request: ScreenshotRequest) -> Result<(), ScreenshotError> {
    let photographer = Photographer::new(request);
    let outcome = photographer.outcome.clone();
    app.photographer = Some(photographer);
    run_window(app).map_err(|e| ScreenshotError::Window(e.to_string()))?;
    Photographer::outcome(&outcome)
}

/// Writes `image` (egui's premultiplied colours) to `path` as an RGBA PNG.
pub fn write_png(image: &ColorImage, path: &Path) -> Result<(), ScreenshotError> {
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_srgba_unmultiplied()).collect();
    let fail = |message: String| ScreenshotError::Write { path: path.to_path_buf(), message };
    let (w, h) =
        (u32::try_from(w).map_err(|e| fail(e.to_string()))?, u32::try_from(h).map_err(|e| fail(e.to_string()))?);
    let rgba =
        image::RgbaImage::from_raw(w, h, bytes).ok_or_else(|| fail("pixel count does not match the size".into()))?;
    rgba.save_with_format(path, image::ImageFormat::Png).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::Color32;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("touchline-screenshot-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn the_delay_must_be_a_non_negative_number() {
        assert!(ScreenshotRequest::new("a.png".into(), 0.0).is_ok());
        assert_eq!(ScreenshotRequest::new("a.png".into(), 2.5).unwrap().after, Duration::from_millis(2500));
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(ScreenshotRequest::new("a.png".into(), bad), Err(ScreenshotError::Delay(_))), "{bad}");
        }
    }

    #[test]
    fn the_png_holds_the_pixels_row_by_row() {
        let dir = scratch("png");
        let path = dir.join("shot.png");
        let mut image = ColorImage::filled([3, 2], Color32::from_rgb(34, 120, 54));
        image.pixels[1] = Color32::from_rgb(255, 140, 0);
        image.pixels[5] = Color32::from_rgba_unmultiplied(200, 100, 50, 128);
        write_png(&image, &path).unwrap();
        let back = image::open(&path).unwrap().to_rgba8();
        assert_eq!(back.dimensions(), (3, 2));
        assert_eq!(back.get_pixel(0, 0).0, [34, 120, 54, 255]);
        assert_eq!(back.get_pixel(1, 0).0, [255, 140, 0, 255]);
        // Unmultiplied again, within the rounding of 8-bit premultiplication.
        let [r, g, b, a] = back.get_pixel(2, 1).0;
        assert_eq!(a, 128);
        assert!(r.abs_diff(200) <= 2 && g.abs_diff(100) <= 2 && b.abs_diff(50) <= 2, "{:?}", back.get_pixel(2, 1));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_path_is_an_error_naming_it() {
        let image = ColorImage::filled([1, 1], Color32::WHITE);
        let path = Path::new("/nonexistent-dir/shot.png");
        let e = write_png(&image, path).unwrap_err();
        assert!(matches!(&e, ScreenshotError::Write { .. }));
        assert!(e.to_string().contains("/nonexistent-dir/shot.png"), "{e}");
    }

    /// One frame at `time` seconds; the viewport commands it sent.
    fn frame(ctx: &egui::Context, p: &mut Photographer, time: f64) -> Vec<egui::ViewportCommand> {
        let input = egui::RawInput { time: Some(time), ..Default::default() };
        let mut out = ctx.run_ui(input, |ui| p.frame(ui.ctx()));
        // No renderer here takes the font texture.
        out.textures_delta.clear();
        out.viewport_output.into_values().flat_map(|v| v.commands).collect()
    }

    #[test]
    fn waits_from_the_first_frame_then_shoots_writes_and_closes() {
        let dir = scratch("stages");
        let path = dir.join("window.png");
        let mut p = Photographer::new(ScreenshotRequest::new(path.clone(), 2.0).unwrap());
        let ctx = egui::Context::default();
        let is_shot = |c: &egui::ViewportCommand| matches!(c, egui::ViewportCommand::Screenshot(_));
        // The clock starts at the first frame, not at zero.
        assert!(!frame(&ctx, &mut p, 10.0).iter().any(is_shot));
        assert!(!frame(&ctx, &mut p, 11.9).iter().any(is_shot));
        let commands = frame(&ctx, &mut p, 12.0);
        let Some(egui::ViewportCommand::Screenshot(callback)) = commands.into_iter().find(is_shot) else {
            panic!("no screenshot asked for after the delay");
        };
        // Nothing written nor closed until the integration hands the picture over.
        assert!(frame(&ctx, &mut p, 12.1).is_empty());
        assert!(!path.exists());
        callback.complete(Arc::new(ColorImage::filled([4, 3], Color32::from_rgb(34, 120, 54))));
        let commands = frame(&ctx, &mut p, 12.2);
        assert!(commands.contains(&egui::ViewportCommand::Close), "{commands:?}");
        assert_eq!(image::open(&path).unwrap().to_rgba8().dimensions(), (4, 3));
        assert!(Photographer::outcome(&p.outcome).is_ok());
        // Once only.
        assert!(frame(&ctx, &mut p, 20.0).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_window_closed_early_reports_no_screenshot() {
        let p = Photographer::new(ScreenshotRequest::new("never.png".into(), 5.0).unwrap());
        assert!(matches!(Photographer::outcome(&p.outcome), Err(ScreenshotError::NotTaken)));
    }
}
