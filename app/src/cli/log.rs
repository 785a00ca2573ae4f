//! `touchline log info|recover|clip|figures`: the match-log tools (thesis
//! §6.1.1; issue 5 items 4 and 6).

use crate::tools::ToolError;
use clap::Subcommand;
use std::path::PathBuf;
use touchline_net::log::clip::{ClipError, ClipReport, export_clip};
use touchline_net::log::figures::measure;
use touchline_net::log::reader::{LogInfo, LogReader};
use touchline_net::log::recorder::RecorderParams;
use touchline_net::log::recover::{RecoverError, RecoverReport, recover};

#[derive(Subcommand, Debug)]
pub enum LogAction {
    /// Duration, channels with their message counts, and robots of a log file.
    Info {
        file: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Rebuild one valid log from a recorder directory's segments (or from
    /// one damaged file), after a crash.
    Recover {
        dir: PathBuf,
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Cut the part of a log between two times into a new, complete log:
    /// every channel's messages in range (other writers' too) and the state
    /// at its start.
    Clip {
        file: PathBuf,
        /// In time, seconds from the log's first message.
        #[arg(long)]
        from: f64,
        /// Out time, seconds from the log's first message.
        #[arg(long)]
        to: f64,
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Measure the logging figures on a synthetic five-robot match.
    Figures {
        /// Length of the simulated match, minutes.
        #[arg(long, default_value_t = 60.0)]
        minutes: f64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Scratch directory for its segments and file (default: a temporary one).
        #[arg(long)]
        dir: Option<PathBuf>,
    },
}

fn json<T: serde::Serialize>(v: &T) -> Result<String, ToolError> {
    serde_json::to_string(v).map_err(|e| ToolError::Runtime(e.into()))
}

/// Runs the command and returns what to print.
pub fn run(action: &LogAction) -> Result<String, ToolError> {
    match action {
        LogAction::Info { file, json: as_json } => {
            let reader = LogReader::open(file).map_err(|e| ToolError::Usage(format!("{}: {e}", file.display())))?;
            let info = reader.info();
            if *as_json { json(&info) } else { Ok(info_text(&info)) }
        }
        LogAction::Recover { dir, out, json: as_json } => {
            let params = RecorderParams::builtin();
            let report = recover(dir, out, params.merged_options()).map_err(|e| match e {
                RecoverError::Write(_) => ToolError::Runtime(anyhow::anyhow!("{}: {e}", out.display())),
                RecoverError::Io { ref path, .. } if path != &dir.display().to_string() => ToolError::Runtime(e.into()),
                other => ToolError::Usage(other.to_string()),
            })?;
            if *as_json { json(&report) } else { Ok(recover_text(&report)) }
        }
        LogAction::Clip { file, from, to, out, json: as_json } => {
            let report = clip(file, *from, *to, out)?;
            if *as_json { json(&report) } else { Ok(clip_text(&report)) }
        }
        LogAction::Figures { minutes, seed, dir } => {
            if !(minutes.is_finite() && *minutes > 0.0 && *minutes <= 600.0) {
                return Err(ToolError::Usage(format!("--minutes {minutes} is not in (0, 600]")));
            }
            let scratch = dir
                .clone()
                .unwrap_or_else(|| std::env::temp_dir().join(format!("touchline-log-figures-{}", std::process::id())));
            let figures = measure(*minutes, &scratch, *seed).map_err(|e| ToolError::Runtime(e.into()));
            if dir.is_none() {
                let _ = std::fs::remove_dir_all(&scratch);
            }
            json(&figures?)
        }
    }
}

/// Seconds from the log's start, as a log time.
fn at_seconds(start_ns: u64, s: f64, name: &str) -> Result<u64, ToolError> {
    if !(s.is_finite() && s >= 0.0) {
        return Err(ToolError::Usage(format!("--{name} {s} is not a time in seconds from the log's start")));
    }
    let ns = (s * 1e9).round();
    if ns >= (u64::MAX - start_ns) as f64 {
        return Err(ToolError::Usage(format!("--{name} {s} s is too far")));
    }
    Ok(start_ns + ns as u64)
}

fn clip(file: &std::path::Path, from: f64, to: f64, out: &std::path::Path) -> Result<ClipReport, ToolError> {
    let mut reader = LogReader::open(file).map_err(|e| ToolError::Usage(format!("{}: {e}", file.display())))?;
    let start =
        reader.start_ns().ok_or_else(|| ToolError::Usage(format!("{}: the log has no messages", file.display())))?;
    let (from_ns, to_ns) = (at_seconds(start, from, "from")?, at_seconds(start, to, "to")?);
    export_clip(&mut reader, from_ns, to_ns, out).map_err(|e| match e {
        ClipError::Reversed { .. } | ClipError::Empty { .. } => {
            ToolError::Usage(format!("{}: --from {from} --to {to}: {e}", file.display()))
        }
        ClipError::Read(_) => ToolError::Usage(format!("{}: {e}", file.display())),
        ClipError::Write(_) | ClipError::Io { .. } => ToolError::Runtime(anyhow::anyhow!("{}: {e}", out.display())),
    })
}

fn clip_text(r: &ClipReport) -> String {
    format!(
        "{} messages ({} of them the state at the in time) on {} channels, {:.1} s, {} bytes into {}",
        r.messages,
        r.carried,
        r.channels.len(),
        r.duration_s,
        r.bytes,
        r.output
    )
}

fn info_text(info: &LogInfo) -> String {
    let mut s = format!("{:.1} s, {} messages, robots {:?}\n", info.duration_s, info.messages, info.robots);
    for c in &info.channels {
        s += &format!("  {:<22} {}\n", c.topic, c.messages);
    }
    s.trim_end().to_string()
}

fn recover_text(r: &RecoverReport) -> String {
    format!(
        "{} messages from {} segments ({} torn, {} unreadable) into {}",
        r.messages,
        r.segments,
        r.torn_segments,
        r.unreadable.len(),
        r.output
    )
}
