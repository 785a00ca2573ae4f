//! The "Lob analyzer" panel: the laser range tool of thesis §6.1.4. The
//! calibration kicks are scanned and analysed
//! ([`capture_calibration_kicks`]); one kick's scans are shown (fig. 6.7)
//! with a kick selector and a scan slider, every fitted parabola (fig. 6.8),
//! and the kick table built from them (§6.1.5), which "Save table" writes
//! in the `assets/kick/robot<N>.toml` format, never over an existing file
//! unless asked to.

use crate::gui::Panel;
use crate::station::view::StationView;
use crate::tools::KickLab;
use egui::{RichText, Ui};
use std::path::PathBuf;
use touchline_agent::kick::kick_power::KickTable;
use touchline_agent::kick::lob_analyzer::LobAnalysis;
use touchline_sim::scenarios::kick_calibration::{CalibrationKick, CapturedKick, calibrate, capture_calibration_kicks};
use touchline_widgets::file_dialog::{FileDialog, FileFilter, PathField};
use touchline_widgets::lob_view::{LabelledCurve, PlanePoint, ScanCluster, ScanScene, show_parabolas, show_scan};

/// Points along each drawn parabola.
const CURVE_POINTS: usize = 80;
/// Height of the scan view, as a share of the panel's.
const SCAN_SHARE: f32 = 0.5;
/// Width of the kick table column, points.
const TABLE_WIDTH: f32 = 430.0;
const SAVE_FIELD_WIDTH: f32 = 260.0;
/// The recent-files list of saved kick tables.
pub const RECENT_KICK_TABLES: &str = "kick-tables";

struct Captured {
    kicks: Vec<CapturedKick>,
    table: Result<(KickTable, Vec<CalibrationKick>), String>,
}

pub struct LobAnalyzerPanel {
    lab: Result<KickLab, String>,
    captured: Option<Captured>,
    /// Index into the captured kicks.
    pub kick: usize,
    /// Index into the kick's recorded scans.
    pub scan: usize,
    pub save_path: String,
    pub overwrite: bool,
    /// The last save's outcome: ok, and what to say.
    pub save_status: Option<(bool, String)>,
    /// The dialog picking where the table goes.
    save_dialog: Option<FileDialog>,
}

impl Default for LobAnalyzerPanel {
    fn default() -> Self {
        Self::new(KickLab::builtin().map_err(|e| e.to_string()))
    }
}

/// "p40-1": power and 1-based trial, as the thesis labels its parabolas.
pub fn kick_label(k: &CapturedKick) -> String {
    format!("p{:.0}-{}", k.power, k.trial + 1)
}

impl LobAnalyzerPanel {
    pub fn new(lab: Result<KickLab, String>) -> Self {
        let robot = lab.as_ref().map_or(0, |l| l.params.robot);
        Self {
            lab,
            captured: None,
            kick: 0,
            scan: 0,
            save_path: format!("kick_table_robot{robot}.toml"),
            overwrite: false,
            save_status: None,
            save_dialog: None,
        }
    }

    /// Scans and analyses the calibration kicks and fits the table.
    pub fn capture(&mut self) {
        let Ok(lab) = &self.lab else { return };
        let kicks = capture_calibration_kicks(&lab.world, &lab.params);
        let table = calibrate(lab.params.robot, &kicks).map_err(|e| e.to_string());
        self.captured = Some(Captured { kicks, table });
        self.select_kick(0);
    }

    pub fn table(&self) -> Option<&KickTable> {
        self.captured.as_ref().and_then(|c| c.table.as_ref().ok()).map(|(t, _)| t)
    }

    pub fn kicks(&self) -> &[CapturedKick] {
        self.captured.as_ref().map_or(&[], |c| &c.kicks)
    }

    /// Selects kick `i` and a scan in the middle of its fitted arc.
    pub fn select_kick(&mut self, i: usize) {
        self.kick = i;
        if let Some(k) = self.kicks().get(i) {
            self.scan = match &k.analysis {
                Ok(a) => a.first_scan + a.fit.fitted_scans.get(a.fit.fitted_scans.len() / 2).copied().unwrap_or(0),
                Err(_) => 0,
            };
        }
    }

    /// Writes the table to `save_path`, refusing an existing file unless
    /// `overwrite` is on.
    pub fn save(&mut self) {
        let Some(table) = self.table() else {
            self.save_status = Some((false, "no kick table to save".into()));
            return;
        };
        let path = PathBuf::from(self.save_path.trim());
        let outcome = if path.as_os_str().is_empty() {
            Err("give a file name".to_string())
        } else if path.exists() && !self.overwrite {
            Err(format!("{} exists: tick \"overwrite\" to replace it", path.display()))
        } else {
            std::fs::write(&path, table.to_toml())
                .map(|()| format!("saved {}", path.display()))
                .map_err(|e| format!("cannot write {}: {e}", path.display()))
        };
        self.overwrite = false;
        self.save_status = Some(match outcome {
            Ok(m) => (true, m),
            Err(m) => (false, m),
        });
    }

    fn scan_scene(&self, k: &CapturedKick, a: Option<&LobAnalysis>) -> ScanScene {
        let [lx, ly] = k.laser_position;
        let plane =
            |p: touchline_agent::frames::Point2<touchline_agent::kick::lob_analyzer::LaserPlane>| -> PlanePoint {
                [p.x + lx, p.y + ly]
            };
        let rec = &k.recording;
        let j = self.scan.min(rec.scans.len().saturating_sub(1));
        let scan_analysis = a.and_then(|a| j.checked_sub(a.first_scan).and_then(|i| a.scans.get(i)));
        let mut moving = vec![false; rec.scans.get(j).map_or(0, |s| s.ranges.len())];
        let mut clusters = Vec::new();
        if let Some(s) = scan_analysis {
            for (ci, c) in s.clusters.iter().enumerate() {
                for &b in &c.beams {
                    if let Some(m) = moving.get_mut(b) {
                        *m = true;
                    }
                }
                clusters.push(ScanCluster {
                    points: c.points.iter().map(|&p| plane(p)).collect(),
                    ball: s.ball_cluster == Some(ci),
                });
            }
        }
        let background = rec
            .scans
            .get(j)
            .map(|s| {
                s.ranges
                    .iter()
                    .enumerate()
                    .filter(|&(b, _)| !moving[b])
                    .filter_map(|(b, r)| r.map(|r| plane(rec.point(b, r))))
                    .collect()
            })
            .unwrap_or_default();
        let upto = j.saturating_sub(a.map_or(0, |a| a.first_scan));
        let centres = a
            .map(|a| a.scans.iter().take(upto + 1).filter_map(|s| s.ball_centre.map(plane)).collect())
            .unwrap_or_default();
        let time = rec.scans.get(j).map_or(0.0, |s| s.time);
        let fit_note = match &k.analysis {
            Ok(a) => format!(
                "D = {:.2} m (true {:.2}), H = {:.2} m (true {:.2}), rms {:.1} cm",
                a.fit.distance,
                k.truth.distance,
                a.fit.height,
                k.truth.height,
                100.0 * a.fit.rms_residual
            ),
            Err(e) => format!("not analysed: {e}"),
        };
        ScanScene {
            background,
            clusters,
            centres,
            centre: scan_analysis.and_then(|s| s.ball_centre).map(plane),
            ball_radius: self.lab.as_ref().map_or(0.11, |l| l.world.ball_radius),
            laser: k.laser_position,
            fit: a.map(|a| a.fit.curve(CURVE_POINTS).into_iter().map(plane).collect()).unwrap_or_default(),
            scene: k.scene.clone(),
            note: format!("{} · scan {} of {} · t = {time:.3} s · {fit_note}", kick_label(k), j + 1, rec.scans.len()),
        }
    }

    fn controls(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            if ui.button("Capture and analyse").clicked() {
                self.capture();
            }
            let labels: Vec<String> = self.kicks().iter().map(kick_label).collect();
            let current = labels.get(self.kick).cloned().unwrap_or_default();
            let mut pick = None;
            egui::ComboBox::from_label("kick").selected_text(current).show_ui(ui, |ui| {
                for (i, l) in labels.iter().enumerate() {
                    if ui.selectable_label(i == self.kick, l).clicked() {
                        pick = Some(i);
                    }
                }
            });
            if let Some(i) = pick {
                self.select_kick(i);
            }
            let scans = self.kicks().get(self.kick).map_or(1, |k| k.recording.scans.len());
            ui.add(egui::Slider::new(&mut self.scan, 0..=scans.saturating_sub(1)).text("scan"));
            if let Err(e) = &self.lab {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
        });
    }

    fn table_column(&mut self, ui: &mut Ui) {
        ui.heading("Kick table");
        match self.captured.as_ref().map(|c| &c.table) {
            None => {
                ui.label("Not captured yet.");
            }
            Some(Err(e)) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            Some(Ok((t, _))) => {
                ui.label(format!("robot {}, θ = {:.1}° (mean over the parabolas)", t.robot, t.elevation.to_degrees()));
                egui::Grid::new("kick_table").striped(true).num_columns(5).show(ui, |ui| {
                    for h in ["power", "D (m)", "H (m)", "V0 (m/s)", "θ (°)"] {
                        ui.strong(h);
                    }
                    ui.end_row();
                    for (s, v) in t.setpoints.iter().zip(&t.speeds) {
                        ui.label(format!("{:.0}", s.power));
                        ui.label(format!("{:.3}", s.distance));
                        ui.label(format!("{:.3}", s.height));
                        ui.label(format!("{v:.2}"));
                        // The setpoint's own exit angle, θ = atan(4H/D).
                        ui.label(format!("{:.1}", (4.0 * s.height / s.distance).atan().to_degrees()));
                        ui.end_row();
                    }
                });
            }
        }
        ui.separator();
        ui.horizontal(|ui| {
            let field = PathField::new("File", &mut self.save_path).width(SAVE_FIELD_WIDTH).show(
                ui,
                &mut self.save_dialog,
                || FileDialog::save_file(RECENT_KICK_TABLES, "Save the kick table", vec![FileFilter::toml()], ""),
            );
            // The dialog asked before replacing a file: save to it at once.
            if field.picked.is_some() && self.table().is_some() {
                self.overwrite = true;
                self.save();
            }
        });
        ui.horizontal(|ui| {
            if ui.add_enabled(self.table().is_some(), egui::Button::new("Save table")).clicked() {
                self.save();
            }
            ui.checkbox(&mut self.overwrite, "overwrite");
        });
        if let Some((ok, m)) = &self.save_status {
            let colour = if *ok { ui.visuals().text_color() } else { ui.visuals().error_fg_color };
            ui.colored_label(colour, m);
        }
        ui.label(RichText::new("Format of assets/kick/robot<N>.toml.").weak().small());
    }

    /// Controls, the scan view, and the parabolas beside the kick table.
    pub fn show(&mut self, ui: &mut Ui) {
        if self.captured.is_none() && self.lab.is_ok() {
            self.capture();
        }
        self.controls(ui);
        let size = ui.available_size();
        let scan_h = (size.y * SCAN_SHARE).max(150.0);
        match self.kicks().get(self.kick) {
            Some(k) => {
                let scene = self.scan_scene(k, k.analysis.as_ref().ok());
                show_scan(ui, &scene, egui::vec2(size.x, scan_h));
            }
            None => {
                ui.allocate_space(egui::vec2(size.x, scan_h));
            }
        }
        let curves: Vec<LabelledCurve> = self
            .kicks()
            .iter()
            .filter_map(|k| {
                let a = k.analysis.as_ref().ok()?;
                let [lx, ly] = k.laser_position;
                let points = a.fit.curve(CURVE_POINTS).into_iter().map(|p| [p.x + lx, p.y + ly]).collect();
                Some(LabelledCurve { label: kick_label(k), points })
            })
            .collect();
        ui.horizontal_top(|ui| {
            let rest = ui.available_size();
            show_parabolas(ui, &curves, egui::vec2((rest.x - TABLE_WIDTH).max(200.0), rest.y));
            ui.vertical(|ui| self.table_column(ui));
        });
    }
}

impl Panel for LobAnalyzerPanel {
    fn title(&self) -> &str {
        "Lob analyzer"
    }

    fn ui(&mut self, ui: &mut Ui, _view: &StationView) {
        self.show(ui);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capture_fills_the_table_and_picks_a_scan_with_the_ball() {
        let mut p = LobAnalyzerPanel::default();
        p.capture();
        let t = p.table().unwrap();
        assert_eq!(t.setpoints.len(), 5);
        assert_eq!(kick_label(&p.kicks()[1]), "p20-2");
        p.select_kick(4);
        let k = &p.kicks()[4];
        let scene = p.scan_scene(k, k.analysis.as_ref().ok());
        assert!(scene.centre.is_some(), "the chosen scan shows the ball");
        assert!(scene.clusters.iter().any(|c| c.ball));
        assert!(scene.background.len() > 100, "{}", scene.background.len());
    }

    #[test]
    fn save_never_overwrites_without_asking() {
        let dir = std::env::temp_dir().join(format!("touchline-lob-panel-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("table.toml");
        std::fs::write(&path, "keep me").unwrap();
        let mut p = LobAnalyzerPanel::default();
        p.capture();
        p.save_path = path.display().to_string();
        p.save();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "keep me");
        assert!(matches!(&p.save_status, Some((false, m)) if m.contains("exists")));
        p.overwrite = true;
        p.save();
        let back = KickTable::from_toml(&std::fs::read_to_string(&path).unwrap(), "table.toml").unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(&back, p.table().unwrap());
        assert!(!p.overwrite, "overwrite is asked for each save");
    }
}
