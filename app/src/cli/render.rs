//! `touchline render`: an offscreen picture of a panel of a running embedded
//! match, or of a tool.

use super::{Failure, seconds, spl_profile};
use crate::gui::{FieldLayers, ViewSource, render_basestation_png};
use crate::runtime::embedded::EmbeddedMatch;
use crate::runtime::spl_embedded::SplEmbedded;
use crate::setup::Setup;
use clap::ValueEnum;
use std::path::PathBuf;
use std::time::Duration;

#[derive(clap::Args, Debug)]
pub(super) struct RenderArgs {
    /// The team set-up (TOML) of the embedded match; the built-in demo team
    /// otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<std::path::PathBuf>,
    /// What to draw.
    #[arg(long, value_enum, required_unless_present = "layout", conflicts_with = "layout")]
    panel: Option<PanelArg>,
    /// A whole window laid out as this preset, around the running embedded
    /// match (replay: the match's last hour in the log player).
    #[arg(long, value_enum)]
    layout: Option<crate::gui::Preset>,
    /// The PNG file to write.
    #[arg(long)]
    out: PathBuf,
    /// Let the embedded match play this long first, s.
    #[arg(long, default_value_t = 4.0)]
    warmup: f64,
    /// Picture width, pixels.
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(64..=8192))]
    width: u32,
    /// Picture height, pixels.
    #[arg(long, default_value_t = 800, value_parser = clap::value_parser!(u32).range(64..=8192))]
    height: u32,
    /// Seed of the embedded match.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The basestation on a hosted SPL match instead of the MSL one.
    #[arg(long)]
    spl: bool,
}

/// How often `render` takes in the team's datagrams while it waits.
const RENDER_WARMUP_POLL: Duration = Duration::from_millis(50);

#[derive(Clone, Copy, Debug, ValueEnum)]
enum PanelArg {
    /// The basestation with its default layers.
    Basestation,
    /// The basestation with every world-model layer on.
    WorldModel,
    /// The sonar lab, after running its default scenario.
    SonarLab,
    /// The lob analyzer, after the calibration capture.
    LobAnalyzer,
    /// The camera calibration panel on the simulated robot, auto-calibrated.
    CameraCalibration,
    /// The MSL cursor on robot 1 of an embedded match.
    Cursor,
    /// The joint puppeteer on robot 1 of a hosted SPL match, two poses captured.
    Puppeteer,
    /// The SPL cursor driving robot 1 of a hosted SPL match.
    CursorSpl,
    /// The league monitor panel on a GameController's datagrams of two teams.
    LeagueMonitor,
    /// The colour calibration panel (NaoCalib) on the simulated robot's camera, automatic table.
    ColourCalibration,
    /// The robot's-eye viewer (NaoViewer) on the simulated robot's camera.
    RobotEye,
}

pub(super) fn run(args: RenderArgs, setup: &Setup) -> Result<(), Failure> {
    if let Some(preset) = args.layout {
        let wait = seconds(Some(args.warmup))?.unwrap_or_default();
        // The replay is of the match's own log, kept in a scratch folder.
        let scratch = std::env::temp_dir().join(format!("touchline-render-{}", std::process::id()));
        let log = if preset == crate::gui::Preset::Replay {
            let params = touchline_net::log::recorder::RecorderParams::builtin();
            Some(crate::station::log::StationLog::open(&scratch, params).map_err(|e| anyhow::anyhow!(e))?)
        } else {
            None
        };
        let rendered = (|| -> Result<(), Failure> {
            let mut source: Box<dyn ViewSource> = if args.spl {
                Box::new(SplEmbedded::start(spl_profile()?, args.seed, log, &setup.team)?)
            } else {
                setup.check_simulated_team()?;
                Box::new(EmbeddedMatch::start_with_log(setup, args.seed, log)?)
            };
            crate::gui::render_layout_png(source.as_mut(), preset, (args.width, args.height), wait, &args.out)?;
            Ok(())
        })();
        if scratch.exists() {
            let _ = std::fs::remove_dir_all(&scratch);
        }
        rendered?;
        eprintln!("rendered {}", args.out.display());
        return Ok(());
    }
    let Some(panel) = args.panel else { return Err(Failure::Usage("render needs --panel or --layout".into())) };
    match (panel, args) {
        (
            panel @ (PanelArg::SonarLab
            | PanelArg::LobAnalyzer
            | PanelArg::CameraCalibration
            | PanelArg::Cursor
            | PanelArg::LeagueMonitor
            | PanelArg::ColourCalibration
            | PanelArg::RobotEye),
            RenderArgs { out, width, height, .. },
        ) => {
            let tool = match panel {
                PanelArg::SonarLab => crate::gui::Tool::SonarLab,
                PanelArg::ColourCalibration => crate::gui::Tool::ColourCalibration,
                PanelArg::RobotEye => crate::gui::Tool::RobotEye,
                PanelArg::CameraCalibration => crate::gui::Tool::CameraCalibration,
                PanelArg::Cursor => crate::gui::Tool::Cursor,
                PanelArg::LeagueMonitor => crate::gui::Tool::LeagueMonitor,
                _ => crate::gui::Tool::LobAnalyzer,
            };
            crate::gui::render_tool_png(tool, setup, (width, height), &out)?;
            eprintln!("rendered {}", out.display());
        }
        (panel @ (PanelArg::Puppeteer | PanelArg::CursorSpl), RenderArgs { out, warmup, width, height, seed, .. }) => {
            let wait = seconds(Some(warmup))?.unwrap_or_default();
            let mut source = SplEmbedded::start(spl_profile()?, seed, None, &setup.team)?;
            let end = std::time::Instant::now() + wait;
            while std::time::Instant::now() < end {
                source.snapshot();
                std::thread::sleep(RENDER_WARMUP_POLL);
            }
            if matches!(panel, PanelArg::Puppeteer) {
                crate::gui::render_puppeteer_png(&mut source, (width, height), &out)?;
            } else {
                crate::gui::render_spl_cursor_png(&mut source, (width, height), &out)?;
            }
            eprintln!("rendered {}", out.display());
        }
        (panel, RenderArgs { out, warmup, width, height, seed, spl, .. }) => {
            let wait = seconds(Some(warmup))?.unwrap_or_default();
            let mut source: Box<dyn ViewSource> = if spl {
                Box::new(SplEmbedded::start(spl_profile()?, seed, None, &setup.team)?)
            } else {
                setup.check_simulated_team()?;
                Box::new(EmbeddedMatch::start(setup, seed)?)
            };
            // Keep taking the team's datagrams while the match warms up, as the
            // GUI does every frame; a full socket buffer would keep only old ones.
            let end = std::time::Instant::now() + wait;
            while std::time::Instant::now() < end {
                source.snapshot();
                std::thread::sleep(RENDER_WARMUP_POLL);
            }
            let layers = if matches!(panel, PanelArg::WorldModel) {
                FieldLayers::all()
            } else if spl {
                // The SPL basestation's point: each robot's line points.
                FieldLayers { line_points: true, ..FieldLayers::default() }
            } else {
                FieldLayers::default()
            };
            render_basestation_png(source.as_mut(), (width, height), layers, &out)?;
            eprintln!("rendered {}", out.display());
        }
    }
    Ok(())
}
