//! The fuzz seed corpus (fuzz/corpus/<target>/) replayed through every reader, with seeded
//! mutations of each file: `valid_*` files parse, `invalid_*` files are refused with one line,
//! and no input — truncated, bit-flipped, spliced or with digits blown up — panics.
//!
//! The same `parsers.rs` drives the cargo-fuzz targets, so this is the fuzzers' smoke test on
//! machines without cargo-fuzz.

#[allow(dead_code)] // scratch_dir() serves the fuzz targets only.
#[path = "../../../fuzz/parsers.rs"]
mod parsers;

use objloc_core::rng::splitmix64;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Draws from SplitMix64 (objloc's seeded mixer); the objloc crate has no `rand` of its own.
struct Draws(u64);

impl Draws {
    fn random_range(&mut self, r: Range<usize>) -> usize {
        self.0 = splitmix64(self.0);
        r.start + (self.0 % (r.end - r.start) as u64) as usize
    }
}

fn corpus(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

/// Seeded mutations of `bytes`: truncation, byte flips, a run of 9s over digits, duplication.
fn mutants(bytes: &[u8], seed: u64) -> Vec<Vec<u8>> {
    let mut rng = Draws(seed ^ 0xF0_22);
    let mut out = vec![Vec::new(), bytes[..bytes.len() / 2].to_vec()];
    for _ in 0..12 {
        let mut m = bytes.to_vec();
        if m.is_empty() {
            break;
        }
        match rng.random_range(0..4) {
            0 => {
                for _ in 0..rng.random_range(1..8) {
                    let i = rng.random_range(0..m.len());
                    m[i] ^= 1 << rng.random_range(0..8);
                }
            }
            1 => {
                let i = rng.random_range(0..m.len());
                m.truncate(i);
            }
            2 => {
                // Blow a number up: counts and sizes become huge.
                if let Some(i) = m.iter().position(|b| b.is_ascii_digit()).map(|first| {
                    let digits: Vec<usize> = (first..m.len())
                        .filter(|&k| m[k].is_ascii_digit())
                        .collect();
                    digits[rng.random_range(0..digits.len())]
                }) {
                    m.splice(i..=i, b"99999999999999999999".iter().copied());
                }
            }
            _ => {
                let i = rng.random_range(0..m.len());
                let tail = m[i..].to_vec();
                m.extend_from_slice(&tail);
            }
        }
        out.push(m);
    }
    out
}

#[test]
fn every_target_has_a_corpus_of_valid_and_invalid_files() {
    for t in parsers::TARGETS {
        let files = corpus(t);
        let name = |p: &PathBuf| p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(files.iter().any(|p| name(p).starts_with("valid")), "{t}");
        assert!(files.iter().any(|p| name(p).starts_with("invalid")), "{t}");
    }
}

#[test]
fn corpus_files_parse_or_fail_as_named_and_mutants_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    for t in parsers::TARGETS {
        for (k, file) in corpus(t).iter().enumerate() {
            let bytes = std::fs::read(file).unwrap();
            let name = file.file_name().unwrap().to_string_lossy();
            let r = parsers::parse(t, &bytes, dir.path());
            if name.starts_with("valid") {
                assert!(r.is_ok(), "{t}/{name}: {r:?}");
            } else if name.starts_with("invalid") {
                let e = r.expect_err(&format!("{t}/{name} should be refused"));
                assert!(!e.is_empty() && !e.contains('\n'), "{t}/{name}: {e}");
            }
            for m in mutants(&bytes, k as u64) {
                if let Err(e) = parsers::parse(t, &m, dir.path()) {
                    assert!(!e.contains('\n'), "{t}/{name} mutant: {e}");
                }
            }
        }
    }
}
