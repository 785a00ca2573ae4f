//! `touchline kick calibrate`: the laser lob calibration's figures and the
//! kick table it writes.

use serde_json::Value;
use std::process::Command;
use touchline_agent::kick::kick_power::KickTable;

fn touchline(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_touchline")).args(args).output().unwrap()
}

#[test]
fn calibrate_prints_the_figures_and_writes_the_shipped_table() {
    let dir = std::env::temp_dir().join(format!("touchline-kick-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("robot2.toml");
    let out = touchline(&["kick", "calibrate", "--json", "--out", out_file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let c: Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().lines().last().unwrap()).unwrap();
    for method in ["uncompensated", "compensated", "through_point"] {
        let f = &c[method];
        let (on, high, low) = (&f["shots_on_height"], &f["shots_too_high"], &f["shots_too_low"]);
        let sum = on.as_u64().unwrap() + high.as_u64().unwrap() + low.as_u64().unwrap();
        assert_eq!(Some(sum), f["shots"].as_u64(), "{f}");
        assert!(f["efficiency"].as_f64().unwrap() <= 1.0, "{f}");
    }
    // The thesis compensation beats the table of a robot at rest.
    assert!(c["compensated"]["efficiency"].as_f64() > c["uncompensated"]["efficiency"].as_f64(), "{c}");
    assert_eq!(c["kicks"].as_array().unwrap().len(), 10);
    let written = KickTable::from_toml(&std::fs::read_to_string(&out_file).unwrap(), "robot2.toml").unwrap();
    let shipped = KickTable::from_toml(include_str!("../../assets/kick/robot2.toml"), "robot2.toml").unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(written, shipped, "the default calibration is the shipped table's");
}

#[test]
fn calibrate_text_is_table_6_1_style_and_seeds_change_it() {
    let out = touchline(&["kick", "calibrate"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    for s in ["on height", "too high", "efficiency", "uncompensated", "thesis (k = 0.7)", "through the aimed point"] {
        assert!(text.contains(s), "{s} missing in\n{text}");
    }
    let other = String::from_utf8(touchline(&["kick", "calibrate", "--seed", "3"]).stdout).unwrap();
    assert_ne!(text, other);
}

#[test]
fn unwritable_out_fails_and_bad_usage_exits_2() {
    let out = touchline(&["kick", "calibrate", "--out", "/nonexistent/dir/t.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/dir/t.toml"));
    assert_eq!(touchline(&["kick", "calibrate", "--seed", "x"]).status.code(), Some(2));
    assert_eq!(touchline(&["kick"]).status.code(), Some(2));
    // A robot that is not the team's is a usage error, not robot 2's table under another name.
    for robot in ["99", "0"] {
        let out = touchline(&["kick", "calibrate", "--robot", robot]);
        assert_eq!(out.status.code(), Some(2), "--robot {robot}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(&format!("robot {robot}")));
    }
}

#[test]
fn an_existing_table_is_overwritten_only_with_force() {
    let dir = std::env::temp_dir().join(format!("touchline-kick-force-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("robot3.toml");
    std::fs::write(&file, "kept").unwrap();
    let path = file.to_str().unwrap();
    let out = touchline(&["kick", "calibrate", "--robot", "3", "--out", path]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "kept");
    let out = touchline(&["kick", "calibrate", "--robot", "3", "--out", path, "--force"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(KickTable::from_toml(&std::fs::read_to_string(&file).unwrap(), "robot3.toml").is_ok());
    std::fs::remove_dir_all(&dir).ok();
}
