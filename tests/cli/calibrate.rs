//! `touchline calibrate --sim --seed K --json`: the JSON contract, the
//! accuracy target of issue 6 (every angle within 0.2° of the hidden
//! offsets of up to 3°), determinism per seed, and bad usage (exit 2).

use serde_json::Value;
use std::process::{Command, Output};

fn touchline(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_touchline")).args(args).output().unwrap()
}

fn json(args: &[&str]) -> Value {
    let out = touchline(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    serde_json::from_str(stdout.lines().last().unwrap()).unwrap()
}

fn angles(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|a| a.as_f64().unwrap()).collect()
}

#[test]
fn simulated_calibration_recovers_the_hidden_offsets() {
    let f = json(&["calibrate", "--sim", "--seed", "3", "--json"]);
    assert_eq!(f["seed"], 3);
    let cameras = f["cameras"].as_array().unwrap();
    assert_eq!(cameras.len(), 2);
    let mut worst: f64 = 0.0;
    for c in cameras {
        let truth = angles(&c["true_offsets_deg"]);
        let estimate = angles(&c["estimated_offsets_deg"]);
        assert_eq!(truth.len(), 3);
        assert!(truth.iter().all(|d| d.abs() <= 3.0) && truth.iter().any(|d| d.abs() > 0.1), "{c}");
        let err = truth.iter().zip(&estimate).map(|(t, e)| (t - e).abs()).fold(0.0, f64::max);
        assert!((err - c["max_abs_error_deg"].as_f64().unwrap()).abs() < 1e-9, "{c}");
        assert!(err <= 0.2, "{c}");
        assert!(c["reprojection_px_rms"].as_f64().unwrap() < 1.0, "{c}");
        worst = worst.max(err);
    }
    assert!((f["max_abs_error_deg"].as_f64().unwrap() - worst).abs() < 1e-9, "{f}");
    assert_eq!(f, json(&["calibrate", "--sim", "--seed", "3", "--json"]), "same seed, same figure");
    let other = json(&["calibrate", "--sim", "--seed", "4", "--json"]);
    assert_ne!(f["cameras"][0]["true_offsets_deg"], other["cameras"][0]["true_offsets_deg"]);
}

#[test]
fn bad_usage_exits_2_with_a_message() {
    for args in [
        &["calibrate", "--seed", "1"][..],
        &["calibrate", "--sim", "--seed", "minus"],
        &["calibrate", "--sim", "--frobnicate"],
    ] {
        let out = touchline(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty(), "{args:?}: a message on stderr");
    }
    let out = touchline(&["calibrate", "--seed", "1"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--sim"));
}
