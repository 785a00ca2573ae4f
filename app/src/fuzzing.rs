//! Fuzz entry point for the station's own config files (issue 8, "Fuzzing";
//! docs/FUZZING.md): the panels' bindings and parameters, the monitor, the
//! load test and the log player. The first input byte picks the parser, as in
//! `touchline_agent::fuzzing::agent_configs`. The team config has its own
//! entry, [`TeamConfig::fuzz`](crate::setup::TeamConfig::fuzz). Only the
//! stable pass (`tests/system/fuzz_corpus.rs`) runs these: a cargo-fuzz target
//! would bring the whole GUI into the instrumented build.

/// Each config file with the shipped file that seeds it.
pub const APP_CONFIGS: &[touchline_agent::fuzzing::ConfigParser] = &[
    ("assets/station/spl_cursor.toml", |t| {
        crate::gui::spl_cursor_panel::SplCursorParams::from_toml(t, "fuzz.toml").is_ok()
    }),
    ("assets/robot/calibration_panel.toml", |t| {
        crate::gui::calibration_panel::CalibrationPanelParams::from_toml(t, "fuzz.toml").is_ok()
    }),
    ("assets/station/puppeteer.toml", |t| {
        crate::gui::puppeteer_panel::PuppeteerParams::from_toml(t, "fuzz.toml").is_ok()
    }),
    ("assets/station/drive.toml", |t| crate::remote::drive::DriveParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/station/player.toml", |t| crate::log::replay::PlayerParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/station/load_test.toml", |t| crate::station::load_test::LoadParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/monitor/monitor.toml", |t| {
        crate::runtime::monitor_params::MonitorParams::from_toml(t, "fuzz.toml").is_ok()
    }),
];

/// The first byte picks one of [`APP_CONFIGS`], the rest is its file.
pub fn app_configs(data: &[u8]) {
    let Some((&pick, rest)) = data.split_first() else { return };
    if let Ok(t) = std::str::from_utf8(rest) {
        (APP_CONFIGS[usize::from(pick) % APP_CONFIGS.len()].1)(t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_station_config_parses_through_its_dispatch_byte() {
        touchline_agent::fuzzing::check_dispatch_seeds("app_configs", APP_CONFIGS, app_configs);
    }
}
