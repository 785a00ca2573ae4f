//! `touchline load`: the load test of issue 8 (the work is in
//! [`crate::station::load_test`]).

use super::{Failure, print_json};
use crate::setup::Setup;
use touchline_net::team::netem::NetemParams;

#[derive(clap::Args, Debug)]
pub(super) struct LoadArgs {
    /// The team set-up (TOML): the station's profile and team; the built-in
    /// demo team otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<std::path::PathBuf>,
    /// Simulated robots sending (default: load_test.toml's).
    #[arg(long)]
    robots: Option<u8>,
    /// Shared states (each followed by a detail) per robot per second.
    #[arg(long)]
    rate: Option<f64>,
    /// How long the robots send (default: load_test.toml's).
    #[arg(long)]
    seconds: Option<f64>,
    /// Ingest without drawing the UI.
    #[arg(long)]
    no_ui: bool,
    /// Faults on the robots' sends, as for `station --netem`.
    #[arg(long, value_name = "FAULTS")]
    netem: Option<NetemParams>,
    /// Seed of the robots' traffic and faults.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The basestation laid out as this preset (default: as it starts, "match").
    #[arg(long, value_enum)]
    layout: Option<crate::gui::Preset>,
    /// Plots drawn side by side, each a field of every robot (localization
    /// quality, battery, speed, ball speed; default: the preset's one).
    #[arg(long)]
    plots: Option<usize>,
    /// Every field layer on.
    #[arg(long)]
    all_layers: bool,
    /// Instead of robots: the "replay" layout's frames while its cursor is
    /// dragged over a synthetic log this long, minutes.
    #[arg(long, value_name = "MINUTES", conflicts_with_all = ["robots", "rate", "no_ui", "netem", "layout", "plots"])]
    scrub: Option<f64>,
    /// Frames timed while scrubbing.
    #[arg(long, default_value_t = 1200, requires = "scrub")]
    frames: usize,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

pub(super) fn run(args: LoadArgs, setup: &Setup) -> Result<(), Failure> {
    if let Some(minutes) = args.scrub {
        return scrub(setup, minutes, args.frames, args.seed, args.json);
    }
    let LoadArgs { robots, rate, seconds: s, no_ui, netem, seed, json, layout, plots, all_layers, .. } = args;
    let base_ui = crate::station::load_test::UiLoad::default();
    let ui = crate::station::load_test::UiLoad {
        preset: layout.unwrap_or(base_ui.preset),
        plots: plots.unwrap_or(base_ui.plots),
        all_layers,
    };
    let base = crate::station::load_test::LoadParams::builtin();
    let params = crate::station::load_test::LoadParams {
        robots: robots.unwrap_or(base.robots),
        rate_hz: rate.unwrap_or(base.rate_hz),
        seconds: s.unwrap_or(base.seconds),
        ..base
    };
    params.validate().map_err(Failure::Usage)?;
    let r = crate::station::load_test::run_load(setup, &params, netem, (!no_ui).then_some(&ui), seed)
        .map_err(|e| anyhow::anyhow!(e))?;
    if json {
        print_json(&r)?;
    } else {
        println!(
            "{} of {} datagrams received ({} lost), {} decode errors; station CPU {:.1} %; UI frame p50 {:.2} ms, p99 {:.2} ms",
            r.shared_received + r.details_received,
            r.datagrams_expected,
            r.datagrams_lost,
            r.decode_errors,
            100.0 * r.station_cpu_fraction,
            r.ui_frame_ms_p50,
            r.ui_frame_ms_p99
        );
    }
    Ok(())
}

fn scrub(setup: &Setup, minutes: f64, frames: usize, seed: u64, json: bool) -> Result<(), Failure> {
    if !(minutes.is_finite() && minutes > 0.0 && minutes <= 600.0) || frames == 0 {
        return Err(Failure::Usage(format!("--scrub {minutes} must be in (0, 600] minutes, with --frames above 0")));
    }
    eprintln!("load: writing {minutes} min of a synthetic ten-robot log, then scrubbing it for {frames} frames");
    let r = crate::station::scrub_load::run_scrub(setup, minutes, frames, seed).map_err(|e| anyhow::anyhow!(e))?;
    if json {
        print_json(&r)?;
    } else {
        println!(
            "replay layout scrubbing {} min ({} messages, {} bytes): frame p50 {:.2} ms, p99 {:.2} ms (CPU p99 {:.2} ms); plots sampled the log in {:.1} s",
            r.log_minutes,
            r.log_messages,
            r.log_bytes,
            r.frame_ms_p50,
            r.frame_ms_p99,
            r.frame_cpu_ms_p99,
            r.plot_sampling_s
        );
    }
    Ok(())
}
