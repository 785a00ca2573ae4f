//! The command line as a newcomer meets it: one line a command in
//! `touchline --help`, only a command's own options in its help, examples in
//! `touchline help COMMAND`, and bad usage refused with status 2 and a
//! message that says what to do.

use std::process::{Command, Output};

#[path = "../common/mod.rs"]
mod common;
use common::BIN;

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run touchline")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

const COMMANDS: [&str; 14] = [
    "station",
    "agent",
    "monitor",
    "sim",
    "match",
    "load",
    "referee",
    "sonar",
    "drive",
    "kick",
    "calibrate",
    "log",
    "render",
    "vision",
];

#[test]
fn the_top_level_help_gives_one_line_a_command() {
    let out = run(&["--help"]);
    assert!(out.status.success());
    let text = stdout(&out);
    let listing: Vec<&str> =
        text.lines().skip_while(|l| !l.starts_with("Commands:")).skip(1).take_while(|l| !l.trim().is_empty()).collect();
    // Every line of the listing starts with a command's name: none wraps.
    for line in &listing {
        let name = line.split_whitespace().next().unwrap_or("");
        assert!(COMMANDS.contains(&name) || name == "help", "a wrapped or unknown line {line:?} in\n{text}");
        assert!(line.len() <= 100, "too long for one line: {line:?}");
    }
    for command in COMMANDS {
        let lines = listing.iter().filter(|l| l.split_whitespace().next() == Some(command)).count();
        assert_eq!(lines, 1, "{command} in\n{text}");
    }
}

#[test]
fn a_commands_help_shows_only_its_own_options_with_its_own_words() {
    for command in ["station", "agent", "monitor", "sim", "match", "load", "drive", "render"] {
        let text = stdout(&run(&[command, "--help"]));
        assert!(text.contains("--config <FILE>"), "{command}:\n{text}");
        assert!(!text.to_lowercase().contains("sonar lab file"), "{command} speaks of the sonar lab file:\n{text}");
        assert!(!text.contains("--log-dir") || command == "station", "{command}:\n{text}");
        assert!(!text.contains("--spl") || command == "render", "{command}:\n{text}");
        // Only the windowed station photographs a window.
        assert_eq!(text.contains("--screenshot"), command == "station", "{command}:\n{text}");
    }
    let sonar = stdout(&run(&["sonar", "--help"]));
    assert!(sonar.contains("The sonar lab file"), "{sonar}");
    for command in ["referee", "log", "calibrate"] {
        let text = stdout(&run(&[command, "--help"]));
        assert!(!text.contains("--config") && !text.contains("--screenshot"), "{command}:\n{text}");
    }
    let drive = stdout(&run(&["drive", "--help"]));
    assert!(drive.contains("where the robot listens and the key to sign"), "{drive}");
}

#[test]
fn help_command_gives_examples() {
    for args in [
        &["help", "drive"][..],
        &["help", "station"],
        &["help", "agent"],
        &["help", "sim"],
        &["help", "match"],
        &["help", "referee", "capture"],
        &["help", "referee", "decode"],
        &["help", "kick", "calibrate"],
        &["help", "log", "export"],
        &["help", "log", "clip"],
    ] {
        let out = run(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        let text = stdout(&out);
        assert!(text.contains("Examples:\n  touchline "), "{args:?}:\n{text}");
    }
}

#[test]
fn options_in_the_wrong_place_are_usage_errors_that_say_why() {
    let cases: [(&[&str], &str); 5] = [
        (&["--screenshot", "x.png", "match", "--seconds", "1"], "--screenshot is for the GUI"),
        (&["station", "--headless", "--screenshot", "x.png", "--seconds", "1"], "not with --headless"),
        (&["--spl", "match", "--seconds", "1"], "takes its own options"),
        (&["--config", "team.toml", "log", "info", "x.mcap"], "`log` takes no team set-up; --config is ignored"),
        (&["--config", "a.toml", "match", "--config", "b.toml"], "--config given twice"),
    ];
    for (args, says) in cases {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
    }
    // A subcommand's option before it, and a value out of range, are the
    // parser's own errors, also status 2.
    for args in
        [&["--seconds", "1", "match"][..], &["render", "--panel", "basestation", "--out", "x.png", "--width", "0"]]
    {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    }
}

#[test]
fn the_config_may_come_before_or_after_the_command() {
    let dir = std::env::temp_dir().join(format!("touchline-usage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let team = dir.join("many.toml");
    let text = include_str!("../../assets/team/demo.toml")
        .replace("# league = \"../leagues/msl.toml\"", "league = \"../leagues/msl.toml\"");
    std::fs::write(&team, text).unwrap();
    let team = team.to_str().unwrap();
    // The override resolves against the team file's folder, where there is none.
    for args in [&["--config", team, "match", "--seconds", "1"][..], &["match", "--seconds", "1", "--config", team]] {
        let out = run(args);
        let why = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{why}");
        let resolved = std::path::absolute(dir.join("../leagues/msl.toml")).unwrap();
        assert!(why.contains("many.toml: league = \"../leagues/msl.toml\""), "{why}");
        assert!(why.contains(&format!("resolves to {}", resolved.display())), "{why}");
    }
    // `drive --league msl` on a humanoid team says how a humanoid is driven,
    // and a humanoid walks by fractions of its step.
    let spl_league = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/leagues/spl.toml");
    let text = include_str!("../../assets/team/demo.toml")
        .replace("# league = \"../leagues/msl.toml\"", &format!("league = {:?}", spl_league.display().to_string()));
    std::fs::write(team_spl(&dir), text).unwrap();
    let out = run(&["drive", "--league", "msl", "--robot", "1", "--config", team_spl(&dir).to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--league spl"), "{}", stderr(&out));
    let out = run(&["drive", "--robot", "1", "--vx", "1.5", "--config", team_spl(&dir).to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("within -1..1"), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn team_spl(dir: &std::path::Path) -> std::path::PathBuf {
    dir.join("spl-team.toml")
}

#[test]
fn a_humanoid_agents_camera_file_and_body_are_checked_before_it_starts() {
    let dir = std::env::temp_dir().join(format!("touchline-usage-camera-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("no-such-camera.toml");
    let out = run(&["agent", "--league", "spl", "--robot", "1", "--camera", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("no-such-camera.toml"), "{}", stderr(&out));
    let bad = dir.join("bad-camera.toml");
    std::fs::write(&bad, "top = 3\n").unwrap();
    let out = run(&["agent", "--league", "spl", "--robot", "1", "--camera", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("bad-camera.toml"), "{}", stderr(&out));
    for args in [
        &["agent", "--robot", "1", "--league", "msl", "--camera", "x.toml"][..],
        &["agent", "--robot", "1", "--league", "msl", "--body", "lola"],
        &["agent", "--robot", "1", "--league", "spl", "--body", "usb"],
        &["sim", "--league", "msl", "--lola", "/tmp"],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
