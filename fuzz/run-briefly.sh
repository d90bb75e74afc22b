#!/usr/bin/env bash
# Runs every fuzz target for a few seconds on its seed corpus (stable toolchain, no sanitizer).
# Usage: fuzz/run-briefly.sh [seconds per target, default 10]. Skips, with a note, when
# cargo-fuzz is not installed (`cargo install cargo-fuzz`); the corpus is then still replayed
# by `cargo test` (crates/objloc/tests/fuzz_corpus.rs). New inputs go to a temporary directory,
# never into fuzz/corpus. Exits non-zero on a crash; a hang is bounded by `timeout`.
set -uo pipefail
cd "$(dirname "$0")"
secs=${1:-10}
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "cargo-fuzz not installed: fuzz targets not run (corpus replayed by cargo test)"
  exit 0
fi
export CARGO_TARGET_DIR=${FUZZ_TARGET_DIR:-target}
start=$(date +%s)
if ! timeout 900 cargo fuzz build -s none; then
  echo "fuzz build failed or timed out (15 min): targets not run"
  exit 1
fi
echo "fuzz targets built in $(( $(date +%s) - start )) s"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
failed=0
for t in $(cargo fuzz list); do
  mkdir -p "$scratch/$t"
  t0=$(date +%s)
  timeout $(( secs + 30 )) cargo fuzz run -s none "$t" "$scratch/$t" "corpus/$t" -- \
    -max_total_time="$secs" -timeout=5 -rss_limit_mb=2048 -artifact_prefix="$scratch/" >"$scratch/$t.log" 2>&1
  rc=$?
  runs=$(grep -o 'Done [0-9]* runs' "$scratch/$t.log" | tail -1)
  echo "fuzz $t: exit $rc, $(( $(date +%s) - t0 )) s, ${runs:-no summary}"
  if [ $rc -ne 0 ]; then
    failed=1
    tail -30 "$scratch/$t.log"
    mkdir -p artifacts && cp "$scratch"/crash-* "$scratch"/timeout-* "$scratch"/oom-* artifacts/ 2>/dev/null
  fi
done
exit $failed
