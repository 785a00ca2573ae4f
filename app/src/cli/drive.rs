//! `touchline drive`: the cursor without its window (the work is in
//! [`crate::remote::drive`]).

use super::{Failure, print_json};
use crate::setup::Setup;
use crate::station::Station;

#[derive(clap::Args, Debug)]
pub(super) struct DriveArgs {
    #[arg(long)]
    robot: u8,
    /// Forward speed, m/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    vx: f64,
    /// Leftward speed, m/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    vy: f64,
    /// Counter-clockwise rate, rad/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    omega: f64,
    #[arg(long, default_value_t = 1.0)]
    seconds: f64,
    /// Sign with this key (hex) instead of the team config's.
    #[arg(long)]
    key: Option<String>,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

pub(super) fn run(args: DriveArgs, setup: &Setup) -> Result<(), Failure> {
    let DriveArgs { robot, vx, vy, omega, seconds, key, json } = args;
    let signer = match key {
        None => setup.team.command_signer(),
        Some(k) => touchline_net::command_auth::CommandSigner::new(
            setup.team.team_number,
            touchline_net::command_auth::TeamKey::from_hex(&k).map_err(|e| Failure::Usage(format!("--key: {e}")))?,
            touchline_net::team::unix_now_us(),
        ),
    };
    let addr = setup.team.network.station;
    let mut station =
        Station::bind(addr, setup.profile.clone()).map_err(|e| anyhow::anyhow!("cannot listen on {addr}: {e}"))?;
    station.set_signer(signer);
    let d = crate::remote::drive::Drive { robot, vx, vy, omega, seconds };
    let figures = crate::remote::drive::drive(&mut station, d, &crate::remote::drive::DriveParams::builtin()).map_err(
        |e| match e {
            crate::remote::drive::DriveError::Bad(m) => Failure::Usage(m),
            other => Failure::Runtime(other.into()),
        },
    )?;
    if json {
        print_json(&figures)?;
    } else {
        let stopped = figures
            .stop_latency_ms
            .map_or_else(|| "never seen to stop".to_string(), |ms| format!("stopped {ms:.1} ms after the last"));
        println!(
            "{} commands sent, {} accepted; latency p99 {:.1} ms; moved {:.3} m; {stopped}",
            figures.commands_sent, figures.commands_accepted, figures.latency_ms_p99, figures.moved_m,
        );
    }
    Ok(())
}
