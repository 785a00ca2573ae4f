//! The short fuzzing pass of CI (issue 8, "Fuzzing"; docs/FUZZING.md): every
//! file of every target's kept corpus (`fuzz/corpus/<target>/`), then
//! deterministic random mutations of them, through the same entry points the
//! cargo-fuzz targets call. No nightly needed. A panic is a finding.
//!
//! `TOUCHLINE_FUZZ_MUTATIONS=<n>` sets the mutations per target (default
//! 2000); `TOUCHLINE_FUZZ_TARGET=<name>` runs one target only.

use std::path::Path;
use touchline_agent::fuzzing::Target;
use touchline_app::setup::TeamConfig;

fn targets() -> Vec<Target> {
    let app = [
        Target { name: "team_config", run: TeamConfig::fuzz },
        Target { name: "app_configs", run: touchline_app::fuzzing::app_configs },
    ];
    let (net, agent, sim) =
        (touchline_net::fuzzing::TARGETS, touchline_agent::fuzzing::TARGETS, touchline_sim::fuzzing::TARGETS);
    net.iter().chain(agent).chain(sim).copied().chain(app).collect()
}

fn corpus(name: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(name);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

/// SplitMix64: deterministic, so a finding replays.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const INTERESTING: &[u8] = &[0, 1, 0x7F, 0x80, 0xFF, b'"', b'=', b'[', b'\n', b'0', b'-'];

/// One to four of: a bit flipped, a byte set, a byte inserted or removed,
/// a range duplicated, the tail cut, or a splice with another corpus file.
fn mutate(rng: &mut Rng, input: &[u8], others: &[Vec<u8>]) -> Vec<u8> {
    let mut b = input.to_vec();
    for _ in 0..=rng.below(4) {
        let len = b.len();
        match rng.below(7) {
            0 if len > 0 => {
                let i = rng.below(len);
                b[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                b[i] = INTERESTING[rng.below(INTERESTING.len())];
            }
            2 => {
                let i = rng.below(len + 1);
                b.insert(i, rng.next() as u8);
            }
            3 if len > 0 => {
                b.remove(rng.below(len));
            }
            4 if len > 0 => {
                let from = rng.below(len);
                let to = (from + 1 + rng.below(16)).min(len);
                let piece = b[from..to].to_vec();
                let at = rng.below(len + 1);
                b.splice(at..at, piece);
            }
            5 if len > 0 => b.truncate(rng.below(len)),
            _ => {
                let other = &others[rng.below(others.len())];
                let cut = rng.below(b.len() + 1);
                let from = rng.below(other.len() + 1);
                b.truncate(cut);
                b.extend_from_slice(&other[from..]);
            }
        }
    }
    b
}

#[test]
fn every_corpus_file_and_mutations_of_them_pass_without_a_panic() {
    let mutations: usize = std::env::var("TOUCHLINE_FUZZ_MUTATIONS").ok().and_then(|v| v.parse().ok()).unwrap_or(2000);
    let only = std::env::var("TOUCHLINE_FUZZ_TARGET").ok();
    for (k, target) in targets().iter().enumerate() {
        if only.as_deref().is_some_and(|o| o != target.name) {
            continue;
        }
        let files = corpus(target.name);
        assert!(!files.is_empty(), "{}: empty corpus", target.name);
        for f in &files {
            (target.run)(f);
        }
        let mut rng = Rng(0x5EED ^ k as u64);
        for _ in 0..mutations {
            let base = rng.below(files.len());
            let input = mutate(&mut rng, &files[base], &files);
            (target.run)(&input);
        }
    }
}

#[test]
fn every_target_has_a_cargo_fuzz_target_and_a_corpus() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    for t in targets() {
        assert!(root.join("corpus").join(t.name).is_dir(), "{}: no corpus", t.name);
        // The station's own parsers get only the stable pass (docs/FUZZING.md).
        if !["team_config", "app_configs"].contains(&t.name) {
            assert!(manifest.contains(&format!("name = \"{}\"", t.name)), "{}: no cargo-fuzz target", t.name);
        }
    }
}

#[test]
fn mutations_change_inputs_deterministically() {
    let others = vec![b"other".to_vec()];
    let a: Vec<_> = (0..50).map(|_| ()).scan(Rng(1), |r, _| Some(mutate(r, b"seed input", &others))).collect();
    let b: Vec<_> = (0..50).map(|_| ()).scan(Rng(1), |r, _| Some(mutate(r, b"seed input", &others))).collect();
    assert_eq!(a, b);
    assert!(a.iter().any(|m| m != b"seed input"));
}
