#!/usr/bin/env bash
# Runs every fuzz target for a few seconds on its seed corpus (stable toolchain, no sanitizer:
# `-s none` needs neither nightly, RUSTC_BOOTSTRAP nor -Zbuild-std).
# Usage: fuzz/run-briefly.sh [seconds per target, default 10]
# Installs cargo-fuzz (`cargo install cargo-fuzz --locked`) when it is missing, builds every
# target once, then runs the built binaries directly (a `cargo fuzz run` per target would
# rebuild whenever a source file changed meanwhile). New inputs go to a temporary directory,
# never into fuzz/corpus. Exits non-zero on a crash, a hang (libFuzzer's -timeout, bounded
# again by `timeout`) or an out-of-memory input; the offending input is copied to
# fuzz/artifacts/. Targets go to $FUZZ_TARGET_DIR (default fuzz/target).
set -uo pipefail
cd "$(dirname "$0")"
secs=${1:-10}
start=$(date +%s)
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "cargo-fuzz not installed: installing it (cargo install cargo-fuzz --locked)"
  if ! cargo install cargo-fuzz --locked --quiet; then
    echo "cannot install cargo-fuzz: fuzz targets not run"
    exit 1
  fi
  echo "cargo-fuzz installed in $(( $(date +%s) - start )) s"
fi
export CARGO_TARGET_DIR=${FUZZ_TARGET_DIR:-target}
t0=$(date +%s)
# cargo-fuzz's own settings, so a later `cargo fuzz run` reuses this build (16 codegen units
# instead of its 1 cost as much CPU time: 6 min 38 s against 6 min 16 s).
if ! timeout 1200 cargo fuzz build -s none; then
  echo "fuzz build failed or timed out (20 min): targets not run"
  exit 1
fi
echo "fuzz targets built in $(( $(date +%s) - t0 )) s"
bin="$CARGO_TARGET_DIR/$(rustc -vV | sed -n 's/^host: //p')/release"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
failed=0
for t in $(cargo fuzz list); do
  mkdir -p "$scratch/$t"
  t0=$(date +%s)
  timeout $(( secs + 30 )) "$bin/$t" "$scratch/$t" "corpus/$t" -max_total_time="$secs" \
    -timeout=5 -rss_limit_mb=2048 -artifact_prefix="$scratch/" >"$scratch/$t.log" 2>&1
  rc=$?
  runs=$(grep -o 'Done [0-9]* runs' "$scratch/$t.log" | tail -1)
  echo "fuzz $t: exit $rc, $(( $(date +%s) - t0 )) s, ${runs:-no summary}"
  if [ $rc -ne 0 ]; then
    failed=1
    tail -30 "$scratch/$t.log"
    mkdir -p artifacts && cp "$scratch"/crash-* "$scratch"/timeout-* "$scratch"/oom-* artifacts/ 2>/dev/null
  fi
done
echo "fuzz: $(cargo fuzz list | wc -l) targets in $(( $(date +%s) - start )) s"
exit $failed
