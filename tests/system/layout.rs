//! The source tree keeps the shape DESIGN.md asks for (issue 18): folders of
//! at most about 20 source files, files of at most about 1,000 lines, and
//! every end-to-end test in a folder of `tests/` named in the root
//! Cargo.toml (`autotests = false`: an unnamed file would never run).

use std::path::{Path, PathBuf};

const MAX_FILES_PER_FOLDER: usize = 20;
const MAX_LINES_PER_FILE: usize = 1000;
const SOURCE_ROOTS: &[&str] = &["agent", "net", "widgets", "app", "tests", "fuzz/fuzz_targets"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every folder below `dir` that holds Rust files, with those files.
fn rust_folders(dir: &Path, out: &mut Vec<(PathBuf, Vec<PathBuf>)>) {
    let mut files = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_folders(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    if !files.is_empty() {
        out.push((dir.to_path_buf(), files));
    }
}

fn all_folders() -> Vec<(PathBuf, Vec<PathBuf>)> {
    let mut out = Vec::new();
    for r in SOURCE_ROOTS {
        rust_folders(&root().join(r), &mut out);
    }
    assert!(out.len() > 30, "the source tree was found: {} folders", out.len());
    out
}

#[test]
fn no_folder_holds_more_than_twenty_source_files() {
    for (dir, files) in all_folders() {
        assert!(files.len() <= MAX_FILES_PER_FOLDER, "{} holds {} source files", dir.display(), files.len());
    }
}

#[test]
fn no_source_file_is_over_a_thousand_lines() {
    for (_, files) in all_folders() {
        for f in files {
            let lines = std::fs::read_to_string(&f).unwrap().lines().count();
            assert!(lines <= MAX_LINES_PER_FILE, "{} has {lines} lines: it is two things", f.display());
        }
    }
}

#[test]
fn every_end_to_end_test_file_is_a_named_test() {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let mut tests = Vec::new();
    rust_folders(&root().join("tests"), &mut tests);
    let mut checked = 0;
    for (dir, files) in tests {
        if dir.ends_with("common") {
            continue;
        }
        assert_ne!(dir, root().join("tests"), "end-to-end tests live in a folder of tests/");
        for f in files {
            let rel = f.strip_prefix(root()).unwrap().to_string_lossy().into_owned();
            assert!(manifest.contains(&format!("path = \"{rel}\"")), "{rel} is not a [[test]] of Cargo.toml");
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} test files found");
}
