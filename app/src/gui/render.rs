//! Offscreen rendering of the basestation through egui_kittest's wgpu
//! renderer: `touchline render`, docs and GUI tests.

use super::{Basestation, FieldLayers, ViewSource};
use egui_kittest::Harness;
use std::path::Path;

/// Frames run before the picture is taken, so that panel sizes settle
/// (panels measure their content in the first frames).
const SETTLE_FRAMES: usize = 4;

/// A test harness showing the basestation at `size` points, fed by `source`
/// every frame. Tests query it by label; [`render_basestation_png`] renders it.
pub fn basestation_harness(source: &mut dyn ViewSource, size: (u32, u32)) -> Harness<'_, Basestation> {
    let mut harness = Harness::builder().with_size(egui::vec2(size.0 as f32, size.1 as f32)).wgpu().build_ui_state(
        move |ui, station: &mut Basestation| {
            let view = source.snapshot();
            station.show(ui, &view);
        },
        Basestation::default(),
    );
    harness.run_steps(SETTLE_FRAMES);
    harness
}

/// Renders the basestation offscreen with the field `layers` on and writes
/// it to `out` as PNG.
pub fn render_basestation_png(
    source: &mut dyn ViewSource,
    size: (u32, u32),
    layers: FieldLayers,
    out: &Path,
) -> anyhow::Result<()> {
    let mut harness = basestation_harness(source, size);
    harness.state_mut().field.layers = layers;
    harness.run_steps(SETTLE_FRAMES);
    let image = harness.render().map_err(|e| anyhow::anyhow!("offscreen render failed: {e}"))?;
    image.save(out).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))
}
