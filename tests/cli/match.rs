//! `touchline match --json`: the summary contract and determinism.

use serde_json::Value;
use std::process::Command;

fn run_match(seed: &str, seconds: &str) -> Value {
    touchline(&["match", "--seconds", seconds, "--seed", seed, "--json"])
}

/// The JSON summary `touchline ARGS` prints as its last line.
fn touchline(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_touchline")).args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    serde_json::from_str(stdout.lines().last().unwrap()).unwrap()
}

/// Loose regression bounds only: the figures themselves come from release runs.
#[test]
fn kidnapped_robots_find_themselves_again() {
    let s = touchline(&["match", "--scenario", "kidnap", "--seconds", "60", "--json"]);
    assert_eq!(s["scenario"], "kidnap");
    assert!(s["kidnaps"].as_u64().unwrap() >= 3, "{s}");
    assert!(s["kidnap_recovered_fraction"].as_f64().unwrap() >= 0.75, "{s}");
    assert!(s["kidnap_recovery_s_p95"].as_f64().unwrap() <= 5.0, "{s}");
}

#[test]
fn airborne_detection_saves_lobs() {
    let s = touchline(&["match", "--scenario", "lob", "--json"]);
    assert_eq!(s["scenario"], "lob");
    assert!(s["lobs"].as_u64().unwrap() >= 20, "{s}");
    assert!(s["crossing_err_m_median"].as_f64().unwrap() <= 0.5, "{s}");
    let with = s["save_rate_with_airborne"].as_f64().unwrap();
    let without = s["save_rate_without_airborne"].as_f64().unwrap();
    assert!(with > without + 0.1, "{s}");
}

/// Everything but what the wall clock measures.
fn without_timings(mut v: Value) -> Value {
    let obj = v.as_object_mut().unwrap();
    for key in ["wall_seconds", "agent_cycle_us_p50", "agent_cycle_us_p99"] {
        assert!(obj.remove(key).is_some(), "summary lacks {key}");
    }
    // The agent cycle's and each localization method's CPU time per step.
    let cpu: Vec<String> = obj.keys().filter(|k| k.contains("_cpu_us_")).cloned().collect();
    assert_eq!(cpu.len(), 6, "{cpu:?}");
    for key in cpu {
        obj.remove(&key);
    }
    v
}

#[test]
fn summary_has_the_contract_fields() {
    let s = run_match("1", "10");
    for key in [
        "league",
        "sim_seconds",
        "wall_seconds",
        "score",
        "agent_cycle_us_p50",
        "agent_cycle_us_p99",
        "agent_cycle_cpu_us_p50",
        "agent_cycle_cpu_us_p99",
        "robots",
        "loc_err_m_median",
        "loc_err_m_p95",
        "loc_err_deg_median",
        "tribots",
        "particle_filter",
        "tribots_cpu_us_p50",
        "particle_filter_cpu_us_p50",
        "ball_err_m_median",
        "ball_raw_err_m_median",
        "teammate_id_precision",
        "teammate_id_recall",
        "track_id_switches_per_min",
        "collisions",
        "setpiece_passes",
        "setpiece_passes_completed",
        "shots",
        "shots_on_height",
        "goals_conceded_from_lobs",
        "fouls_committed",
    ] {
        assert!(s.get(key).is_some(), "missing {key}: {s}");
    }
    // Every judged shot either came in under the bar or did not.
    assert!(s["shots_on_height"].as_u64() <= s["shots"].as_u64());
    assert!(s["setpiece_passes_completed"].as_u64() <= s["setpiece_passes"].as_u64());
    // The opening kick-off is ours: its first kick is a set-piece pass.
    assert!(s["setpiece_passes"].as_u64().unwrap() >= 1, "{s}");
    assert_eq!(s["league"], "msl");
    assert!((s["sim_seconds"].as_f64().unwrap() - 10.0).abs() < 0.02);
    assert_eq!(s["robots"].as_array().unwrap().len(), 5);
}

#[test]
fn same_seed_same_summary() {
    let a = without_timings(run_match("7", "15"));
    let b = without_timings(run_match("7", "15"));
    assert_eq!(a, b);
    let c = without_timings(run_match("8", "15"));
    assert_ne!(a, c, "a different seed should play a different match");
}

/// `match --league spl`: five humanoids localize by look-around; the summary
/// carries the SPL figures and the hidden-offsets comparison.
#[test]
fn spl_match_reports_look_around_localization() {
    let s = touchline(&["match", "--league", "spl", "--seconds", "30", "--seed", "2", "--json"]);
    assert_eq!(s["league"], "spl");
    assert!(s["agent_cycles"].as_u64().unwrap() >= 5 * 3000 - 5, "{s}");
    assert!(s["look_arounds"].as_u64().unwrap() >= 5, "{s}");
    assert!(s["loc_err_m_median"].as_f64().unwrap() <= 0.15, "{s}");
    assert!(s["agent_cycle_us_p99"].as_f64().unwrap() > 0.0, "{s}");
    for key in ["falls", "penalties", "vision_fps", "localizer_us_p50"] {
        assert!(s.get(key).is_some(), "summary lacks {key}: {s}");
    }
    let h = &s["hidden_offsets"];
    let uncorrected = h["uncorrected"]["loc_err_m_median"].as_f64().unwrap();
    let automatic = h["automatic"]["loc_err_m_median"].as_f64().unwrap();
    assert!(automatic < uncorrected, "{h}");
    assert_eq!(s["robots"].as_array().unwrap().len(), 5);
}

#[test]
fn spl_rejects_msl_scenarios() {
    let out = Command::new(env!("CARGO_BIN_EXE_touchline"))
        .args(["match", "--league", "spl", "--scenario", "lob", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_match_of_no_time_is_a_usage_error() {
    for league in ["msl", "spl"] {
        let out = Command::new(env!("CARGO_BIN_EXE_touchline"))
            .args(["match", "--league", league, "--seconds", "0", "--json"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{league}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stderr).contains("--seconds 0"));
    }
}
