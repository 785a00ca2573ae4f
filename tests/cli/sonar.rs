//! `touchline sonar`: the JSON contract, determinism per seed, avoidance
//! against the straight reference, and bad usage.

use serde_json::Value;
use std::process::{Command, Output};

fn touchline(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_touchline")).args(args).output().unwrap()
}

/// The JSON object `touchline ARGS` prints as its last line.
fn json(args: &[&str]) -> Value {
    let out = touchline(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    serde_json::from_str(stdout.lines().last().unwrap()).unwrap()
}

#[test]
fn scenario_json_has_the_figures_and_is_seeded() {
    let args = ["sonar", "--scenario", "3", "--runs", "3", "--seed", "4", "--json"];
    let a = json(&args);
    for key in ["min_distance_m", "time_s", "hits", "runs", "reached", "number_of_sections", "max_sonar_opening"] {
        assert!(a.get(key).is_some(), "{key} missing in {a}");
    }
    assert_eq!(a["runs"], 3);
    assert_eq!(a["scenario"], 3);
    assert_eq!(a, json(&args), "same seed, same figures");
    let other = json(&["sonar", "--scenario", "3", "--runs", "3", "--seed", "5", "--json"]);
    assert_ne!(a["min_distance_m"], other["min_distance_m"], "another seed, other noise");
}

#[test]
fn avoidance_keeps_clear_of_the_obstacle_the_reference_hits() {
    let with = json(&["sonar", "--scenario", "1", "--json"]);
    let without = json(&["sonar", "--scenario", "1", "--no-avoid", "--json"]);
    assert_eq!(with["hits"], 0, "{with}");
    assert_eq!(without["hits"], 1, "{without}");
    assert!(with["min_distance_m"].as_f64().unwrap() > 0.0, "{with}");
    assert!(without["min_distance_m"].as_f64().unwrap() < 0.0, "{without}");
    // Sections and opening are taken from the command line.
    let wide = json(&["sonar", "--scenario", "2", "--sections", "30", "--opening", "1.5", "--json"]);
    assert_eq!((wide["number_of_sections"].as_u64(), wide["max_sonar_opening"].as_f64()), (Some(30), Some(1.5)));
}

#[test]
fn table_has_three_configurations_per_scenario() {
    let t = json(&["sonar", "--table", "--json"]);
    let rows = t["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row["scenario"], (i / 3 + 1) as u64, "{row}");
        let runs = if row["scenario"] == 3 { 8 } else { 1 };
        assert_eq!(row["runs"], runs, "{row}");
        assert!(row.get("min_distance_m").is_some() && row.get("time_s").is_some(), "{row}");
    }
    let text = String::from_utf8(touchline(&["sonar", "--table"]).stdout).unwrap();
    assert!(text.contains("config 3") && text.contains("/ 8"), "{text}");
}

#[test]
fn bad_values_exit_2_with_a_message() {
    for (args, says) in [
        (&["sonar", "--scenario", "4"][..], "no scenario 4"),
        (&["sonar", "--scenario", "1", "--sections", "1"], "number_of_sections"),
        (&["sonar", "--scenario", "1", "--opening", "-1"], "max_sonar_opening"),
        (&["sonar", "--scenario", "1", "--runs", "0"], "--runs"),
        (&["sonar", "--scenario", "x"], "invalid value"),
        (&["sonar"], "--scenario"),
        (&["sonar", "--scenario", "1", "--config", "/nonexistent/lab.toml"], "/nonexistent/lab.toml"),
    ] {
        let out = touchline(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
