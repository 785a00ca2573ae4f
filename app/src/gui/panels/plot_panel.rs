//! Plots: any number the station hears over time, several series to a plot,
//! picked from a tree of robots, channels and fields. Live, each plot keeps
//! what it sampled; in replay it shows the whole log, sampled on a reader of
//! its own, with the player's cursor drawn across it, and a click seeks the
//! player there.

use crate::gui::Panel;
use crate::log::replay::LogOrigin;
use crate::log::series_sampler::{SampledSeries, SamplingParams, spawn_sampler};
use crate::station::numeric_fields::{Channel, SeriesKey, ViewSampler, field_tree};
use crate::station::view::StationView;
use egui::PopupCloseBehavior;
use egui::containers::menu::{MenuButton, MenuConfig};
use egui_plot::{Corner, Legend, Line, Plot, PlotPoint, VLine};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::mpsc::Receiver;
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::league::LeagueProfile;

const BUILTIN: &str = include_str!("../../../../assets/station/plots.toml");
/// The label of the button that adds a series, which tests find a plot by.
pub const PLOT_LABEL: &str = "Add series";
/// A series' line, points: thin, as a plot of many robots needs.
const LINE_WIDTH: f32 = 1.0;
/// Screen width of one decimation bucket, points (two samples a bucket).
const PIXELS_PER_BUCKET: f32 = 4.0;
/// The narrowest live window drawn, s, so a plot just opened has an x axis.
const MIN_SPAN_S: f64 = 1.0;

/// `assets/station/plots.toml`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotParams {
    pub live_rate_hz: f64,
    pub max_live_points: usize,
    pub windows_s: Vec<f64>,
    pub default_window_s: f64,
    pub max_replay_samples: usize,
    pub min_replay_step_s: f64,
}

impl PlotParams {
    pub fn from_toml(text: &str, source: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(p.live_rate_hz) || !positive(p.min_replay_step_s) {
            return Err(invalid(source, "live_rate_hz and min_replay_step_s must be positive"));
        }
        if p.max_live_points < 2 || p.max_replay_samples < 2 {
            return Err(invalid(source, "max_live_points and max_replay_samples must be at least 2"));
        }
        if p.windows_s.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(invalid(source, "windows_s must be 0 (everything) or positive"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN, "assets/station/plots.toml")
            .expect("the built-in plot parameters are checked by a test")
    }

    fn sampling(&self) -> SamplingParams {
        SamplingParams { max_samples: self.max_replay_samples, min_step_s: self.min_replay_step_s }
    }
}

/// What a plot remembers between runs: its series and window.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlotSettings {
    pub series: Vec<SeriesKey>,
    /// The live window, s; 0 for everything kept.
    pub window_s: f64,
    /// A field added for every robot heard, until the operator picks series by hand.
    pub follow: Option<FollowedField>,
}

/// One field of one channel, plotted for every robot heard.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FollowedField {
    pub channel: Channel,
    pub path: String,
}

/// The log the plot shows while the player replays one.
pub struct ReplayFrame<'a> {
    /// Different for each log opened, so a new log is sampled afresh.
    pub replay_id: u64,
    pub origin: &'a LogOrigin,
    pub league: &'a Arc<LeagueProfile>,
    /// The player's cursor, s from the log's start.
    pub cursor_s: f64,
}

enum Replayed {
    Pending { rx: Receiver<Result<SampledSeries, String>> },
    Ready(Vec<Vec<PlotPoint>>),
    Failed(String),
}

/// The series sampled from one log, for one set of keys.
struct ReplayState {
    replay_id: u64,
    keys: Vec<SeriesKey>,
    series: Replayed,
}

pub struct PlotPanel {
    params: PlotParams,
    pub series: Vec<SeriesKey>,
    pub window_s: f64,
    /// Live samples, one list per series, in time order.
    live: Vec<Vec<PlotPoint>>,
    last_sample_s: Option<f64>,
    replay: Option<ReplayState>,
    /// The player's cursor this frame, when replaying.
    cursor_s: Option<f64>,
    seek: Option<f64>,
    /// The picker's filter, as typed.
    filter: String,
    pub follow: Option<FollowedField>,
    plot_rect: Option<egui::Rect>,
}

impl Default for PlotPanel {
    fn default() -> Self {
        let params = PlotParams::builtin();
        let window_s = params.default_window_s;
        PlotPanel {
            params,
            series: Vec::new(),
            window_s,
            live: Vec::new(),
            last_sample_s: None,
            replay: None,
            cursor_s: None,
            seek: None,
            filter: String::new(),
            follow: None,
            plot_rect: None,
        }
    }
}

impl PlotPanel {
    /// A plot of `field` for every robot heard.
    pub fn following((channel, path): (Channel, &str)) -> Self {
        PlotPanel { follow: Some(FollowedField { channel, path: path.to_string() }), ..PlotPanel::default() }
    }

    pub fn from_settings(settings: &PlotSettings) -> Self {
        let mut p =
            PlotPanel { series: settings.series.clone(), follow: settings.follow.clone(), ..PlotPanel::default() };
        if p.params.windows_s.contains(&settings.window_s) {
            p.window_s = settings.window_s;
        }
        p.live = vec![Vec::new(); p.series.len()];
        p
    }

    pub fn settings(&self) -> PlotSettings {
        PlotSettings { series: self.series.clone(), window_s: self.window_s, follow: self.follow.clone() }
    }

    /// Adds a series (once).
    pub fn add(&mut self, key: SeriesKey) {
        if !self.series.contains(&key) {
            self.series.push(key);
            self.live.push(Vec::new());
        }
    }

    /// Removes a series; the plot stops adding robots by itself.
    pub fn remove(&mut self, index: usize) {
        self.follow = None;
        if index < self.series.len() {
            self.series.remove(index);
            self.live.remove(index);
        }
    }

    /// The live samples of series `index`, (station time s, value).
    pub fn live_points(&self, index: usize) -> &[PlotPoint] {
        self.live.get(index).map_or(&[], Vec::as_slice)
    }

    /// The replayed log's samples of series `index`, once sampled.
    pub fn replay_points(&self, index: usize) -> Option<&[PlotPoint]> {
        match &self.replay.as_ref()?.series {
            Replayed::Ready(s) => s.get(index).map(Vec::as_slice),
            _ => None,
        }
    }

    /// Whether the log's series are still being sampled.
    pub fn sampling(&self) -> bool {
        matches!(self.replay.as_ref().map(|r| &r.series), Some(Replayed::Pending { .. }))
    }

    /// Samples the live view, at most at the configured rate; called every
    /// frame whether the plot is shown or not, so a hidden plot misses nothing.
    pub fn record(&mut self, view: &StationView) {
        self.record_from(&mut ViewSampler::new(view));
    }

    /// As [`PlotPanel::record`], sharing `sampler`'s serialised messages with
    /// the frame's other plots.
    pub fn record_from(&mut self, sampler: &mut ViewSampler<'_>) {
        let view = sampler.view();
        let t = view.time;
        if self.last_sample_s.is_some_and(|last| t < last) {
            // A new source (a restart): its clock starts again.
            self.live.iter_mut().for_each(Vec::clear);
        } else if self.last_sample_s.is_some_and(|last| t - last < 1.0 / self.params.live_rate_hz) {
            return;
        }
        self.last_sample_s = Some(t);
        if let Some(f) = self.follow.clone() {
            for robot in view.robots.keys() {
                self.add(SeriesKey { robot: Some(*robot), channel: f.channel, path: f.path.clone() });
            }
        }
        let max = self.params.max_live_points;
        for (points, value) in self.live.iter_mut().zip(sampler.sample(&self.series)) {
            if let Some(v) = value {
                points.push(PlotPoint::new(t, v));
                thin(points, max);
            }
        }
    }

    /// Tells the plot what the player replays this frame (`None` when live).
    pub fn follow(&mut self, replay: Option<ReplayFrame<'_>>) {
        let Some(frame) = replay else {
            self.replay = None;
            self.cursor_s = None;
            return;
        };
        self.cursor_s = Some(frame.cursor_s);
        let stale = self.replay.as_ref().is_none_or(|r| r.replay_id != frame.replay_id || r.keys != self.series);
        if stale {
            let rx =
                spawn_sampler(frame.origin.clone(), frame.league.clone(), self.series.clone(), self.params.sampling());
            self.replay = Some(ReplayState {
                replay_id: frame.replay_id,
                keys: self.series.clone(),
                series: Replayed::Pending { rx },
            });
        }
        if let Some(r) = &mut self.replay
            && let Replayed::Pending { rx } = &r.series
            && let Ok(result) = rx.try_recv()
        {
            r.series = match result {
                Ok(s) => Replayed::Ready(
                    s.into_iter()
                        .map(|points| points.into_iter().map(|[x, y]| PlotPoint::new(x, y)).collect())
                        .collect(),
                ),
                Err(e) => Replayed::Failed(e),
            };
        }
    }

    /// The player's cursor as the plot last drew it, s from the log's start.
    pub fn cursor_s(&self) -> Option<f64> {
        self.cursor_s
    }

    /// Where the plot was last drawn on screen, points.
    pub fn plot_rect(&self) -> Option<egui::Rect> {
        self.plot_rect
    }

    /// Where the operator clicked the plot to seek the player, s from the log's start.
    pub fn take_seek(&mut self) -> Option<f64> {
        self.seek.take()
    }

    fn header(&mut self, ui: &mut egui::Ui, view: &StationView) {
        ui.horizontal_wrapped(|ui| {
            let config = MenuConfig::new().close_behavior(PopupCloseBehavior::CloseOnClickOutside);
            MenuButton::new(PLOT_LABEL).config(config).ui(ui, |ui| self.picker(ui, view));
            if self.cursor_s.is_none() {
                let label = |w: f64| if w == 0.0 { "everything".to_string() } else { format!("last {w} s") };
                egui::ComboBox::from_id_salt("plot_window").selected_text(label(self.window_s)).show_ui(ui, |ui| {
                    for w in self.params.windows_s.clone() {
                        ui.selectable_value(&mut self.window_s, w, label(w));
                    }
                });
            }
            if ui.button("Clear").on_hover_text("Forget the live samples").clicked() {
                self.live.iter_mut().for_each(Vec::clear);
            }
            let mut removed = None;
            let title = format!("Series ({})", self.series.len());
            ui.add_enabled_ui(!self.series.is_empty(), |ui| {
                MenuButton::new(title).ui(ui, |ui| {
                    for (i, key) in self.series.iter().enumerate() {
                        if ui.button(format!("× {}", key.label())).on_hover_text("Remove this series").clicked() {
                            removed = Some(i);
                        }
                    }
                })
            });
            if let Some(i) = removed {
                self.remove(i);
            }
            if let Some(field) = common_field(&self.series) {
                ui.weak(field);
            }
        });
    }

    /// The tree of robots, channels and fields, filtered by what is typed.
    fn picker(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let filter = ui.add(egui::TextEdit::singleline(&mut self.filter).hint_text("filter: quality, battery, angle…"));
        filter.request_focus();
        let needle = self.filter.to_lowercase();
        let mut chosen = None;
        egui::ScrollArea::vertical().max_height(420.0).show(ui, |ui| {
            let tree = field_tree(view);
            if tree.is_empty() {
                ui.weak("nothing heard yet");
            }
            for (robot, channel, fields) in &tree {
                let shown: Vec<_> = fields.iter().filter(|f| f.label.to_lowercase().contains(&needle)).collect();
                if shown.is_empty() {
                    continue;
                }
                let head = match robot {
                    Some(r) => format!("Robot {r} · {}", channel.label()),
                    None => format!("Team · {}", Channel::Game.label()),
                };
                egui::CollapsingHeader::new(head).default_open(!needle.is_empty()).show(ui, |ui| {
                    for f in shown {
                        let text = format!("{}  = {:.3}", f.label, f.value);
                        if ui.selectable_label(false, text).clicked() {
                            chosen = Some(SeriesKey { robot: *robot, channel: *channel, path: f.path.clone() });
                        }
                    }
                });
            }
        });
        if let Some(key) = chosen {
            self.follow = None;
            self.add(key);
        }
    }
}

/// The field every series plots, when they all plot the same one of
/// different robots ("robot.localization_quality"): the legend then names
/// only the robots.
fn common_field(series: &[SeriesKey]) -> Option<String> {
    let first = series.first()?;
    let same = series.iter().all(|k| k.channel == first.channel && k.path == first.path);
    same.then(|| first.path.trim_start_matches('/').replace('/', "."))
}

/// A series' name in the legend: the robot alone when the field is common.
fn legend_name(key: &SeriesKey, common: bool) -> String {
    match (common, key.robot) {
        (true, Some(r)) => format!("robot {r}"),
        _ => key.label(),
    }
}

/// Keeps `points` under `max` by thinning its older half to every other sample.
fn thin(points: &mut Vec<PlotPoint>, max: usize) {
    if points.len() <= max {
        return;
    }
    let half = points.len() / 2;
    let mut k = 0;
    points.retain(|_| {
        k += 1;
        k > half || k % 2 == 0
    });
}

/// `points` cut to at most two a bucket (its lowest and highest, in time
/// order) over `buckets` even runs of samples, so that a spike survives the
/// thinning; unchanged when they are few enough already.
fn min_max_decimated(points: &[PlotPoint], buckets: usize) -> Vec<PlotPoint> {
    if points.len() <= 2 * buckets {
        return points.to_vec();
    }
    let run = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in points.chunks(run) {
        let (mut lo, mut hi) = (0, 0);
        for (k, p) in chunk.iter().enumerate() {
            if p.y < chunk[lo].y {
                lo = k;
            }
            if p.y > chunk[hi].y {
                hi = k;
            }
        }
        let (first, second) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[first]);
        if second != first {
            out.push(chunk[second]);
        }
    }
    out
}

/// The samples at or after `from_s` (points are in time order).
fn since(points: &[PlotPoint], from_s: f64) -> &[PlotPoint] {
    &points[points.partition_point(|p| p.x < from_s)..]
}

impl Panel for PlotPanel {
    fn title(&self) -> &str {
        "Plot"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        self.header(ui, view);
        if self.series.is_empty() {
            ui.weak("Add a series: any number a robot or the team sends, such as robot.localization_quality.");
            return;
        }
        if let Some(Replayed::Failed(e)) = self.replay.as_ref().map(|r| &r.series) {
            ui.colored_label(ui.visuals().warn_fg_color, format!("cannot sample the log: {e}"));
        } else if self.sampling() {
            ui.weak("sampling the log…");
        }
        let replaying = self.cursor_s.is_some();
        let from_s = if self.window_s > 0.0 { view.time - self.window_s } else { f64::NEG_INFINITY };
        // A window longer than what was heard starts at the first sample.
        let first_s = self.live.iter().filter_map(|p| p.first()).map(|p| p.x).fold(f64::INFINITY, f64::min);
        let from_s = from_s.max(first_s.min(view.time)).min(view.time - MIN_SPAN_S);
        let common = common_field(&self.series).is_some();
        let names: Vec<String> = self.series.iter().map(|k| legend_name(k, common)).collect();
        // No more than a point per pixel or two: what a screen can show of them.
        let buckets = (ui.available_width() / PIXELS_PER_BUCKET).max(1.0) as usize;
        let series: Vec<Vec<PlotPoint>> = (0..self.series.len())
            .map(|i| if replaying { self.replay_points(i).unwrap_or(&[]) } else { since(self.live_points(i), from_s) })
            .map(|points| min_max_decimated(points, buckets))
            .collect();
        let cursor = self.cursor_s;
        // Live and each log keep their own zoom: a log's axis starts from the whole log.
        let id = self.replay.as_ref().map_or(("live plot", 0), |r| ("replay plot", r.replay_id));
        let mut plot = Plot::new(id).legend(Legend::default().position(Corner::LeftBottom)).x_axis_label("time, s");
        if !replaying && self.window_s > 0.0 {
            // Live with a window: the x axis scrolls with the station's clock.
            plot = plot.include_x(from_s).include_x(view.time).auto_bounds([false, true]);
        }
        let response = plot.show(ui, |plot_ui| {
            if !replaying && self.window_s > 0.0 {
                plot_ui.set_plot_bounds_x(from_s..=view.time);
            }
            for (name, points) in names.iter().zip(&series) {
                plot_ui.line(Line::new(name.clone(), points.as_slice()).width(LINE_WIDTH).allow_band(false));
            }
            if let Some(t) = cursor {
                plot_ui.vline(VLine::new("cursor", t).color(egui::Color32::WHITE));
            }
            let clicked = plot_ui.response().clicked();
            plot_ui.pointer_coordinate().filter(|_| clicked).map(|p| p.x)
        });
        self.plot_rect = Some(response.response.rect);
        if replaying {
            response.response.on_hover_text("Click to move the replay cursor here");
        }
        if replaying && let Some(t) = response.inner {
            self.seek = Some(t.max(0.0));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_parameters_parse_and_nonsense_is_refused() {
        let p = PlotParams::builtin();
        assert!(p.windows_s.contains(&p.default_window_s));
        let bad = BUILTIN.replace("live_rate_hz = 20.0", "live_rate_hz = 0.0");
        assert!(PlotParams::from_toml(&bad, "plots.toml").is_err());
    }

    #[test]
    fn thinning_keeps_the_newest_half_whole_and_the_ends() {
        let mut points: Vec<PlotPoint> = (0..10).map(|i| PlotPoint::new(f64::from(i), 0.0)).collect();
        thin(&mut points, 8);
        let xs: Vec<f64> = points.iter().map(|p| p.x).collect();
        assert_eq!(xs, [1.0, 3.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        assert_eq!(since(&points, 6.5).len(), 3);
    }

    #[test]
    fn decimation_keeps_each_runs_extremes_in_time_order_and_leaves_few_points_alone() {
        let points: Vec<PlotPoint> =
            (0..12).map(|i| PlotPoint::new(f64::from(i), if i == 5 { 9.0 } else { f64::from(i % 3) })).collect();
        assert_eq!(min_max_decimated(&points, 6).len(), 12);
        let thinned = min_max_decimated(&points, 3);
        let xy: Vec<[f64; 2]> = thinned.iter().map(|p| [p.x, p.y]).collect();
        // Runs of four: 0..3, 4..7 (the spike at 5), 8..11.
        assert_eq!(xy, [[0.0, 0.0], [2.0, 2.0], [5.0, 9.0], [6.0, 0.0], [8.0, 2.0], [9.0, 0.0]]);
    }

    #[test]
    fn live_sampling_is_rate_limited_and_a_restarted_source_starts_afresh() {
        let mut plot = PlotPanel::default();
        plot.add(SeriesKey { robot: None, channel: Channel::Game, path: "/messages".into() });
        let mut view = StationView::empty(crate::setup::Setup::load(None).unwrap().profile);
        for (k, t) in [0.0, 0.01, 0.05, 0.2].into_iter().enumerate() {
            view.time = t;
            view.messages = k as u64;
            plot.record(&view);
        }
        let got: Vec<[f64; 2]> = plot.live_points(0).iter().map(|p| [p.x, p.y]).collect();
        assert_eq!(got, [[0.0, 0.0], [0.05, 2.0], [0.2, 3.0]]);
        view.time = 0.0;
        plot.record(&view);
        assert_eq!(plot.live_points(0).len(), 1);
        let settings = plot.settings();
        assert_eq!(PlotPanel::from_settings(&settings).series, plot.series);
    }
}
