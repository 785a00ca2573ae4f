//! The basestation's frames without a window, for the frame-time figures:
//! an egui context run as eframe runs it (one pass per frame, its shapes
//! tessellated for the GPU), without the accessibility tree that the test
//! harness builds on every frame and a window builds only for a screen
//! reader. The GPU's upload and drawing are not counted.

use super::{Basestation, ViewSource};

pub struct FrameDriver {
    pub ctx: egui::Context,
    size: egui::Vec2,
    /// The time handed to egui, s: one frame period per frame.
    time: f64,
    frame_s: f64,
}

impl FrameDriver {
    pub fn new(size: (u32, u32), frame_rate_hz: f64) -> Self {
        FrameDriver {
            ctx: egui::Context::default(),
            size: egui::vec2(size.0 as f32, size.1 as f32),
            time: 0.0,
            frame_s: 1.0 / frame_rate_hz,
        }
    }

    /// One frame of `station` on `source`, tessellated; returns the triangles' count.
    pub fn frame(&mut self, station: &mut Basestation, source: &mut dyn ViewSource) -> usize {
        self.time += self.frame_s;
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, self.size)),
            time: Some(self.time),
            predicted_dt: self.frame_s as f32,
            ..Default::default()
        };
        let mut output = self.ctx.run_ui(input, |ui| station.frame(ui, source));
        // No GPU to upload the font atlas to: the textures are let go.
        output.textures_delta.clear();
        let meshes = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        meshes.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::station::view::StationView;

    struct Empty(StationView);

    impl ViewSource for Empty {
        fn snapshot(&mut self) -> StationView {
            self.0.clone()
        }
    }

    #[test]
    fn frames_draw_the_basestation_without_a_window() {
        let mut source = Empty(StationView::empty(crate::setup::Setup::load(None).unwrap().profile));
        let mut station = Basestation::default();
        let mut driver = FrameDriver::new((1280, 800), 60.0);
        let meshes: Vec<usize> = (0..3).map(|_| driver.frame(&mut station, &mut source)).collect();
        assert!(meshes.iter().all(|m| *m > 0), "{meshes:?}");
    }
}
