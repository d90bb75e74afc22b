"""The demo through Python against the CLI: `objloc demo --json` (simulate the default world,
localize globally in it) timed as a process, and the same work through the binding —
`objloc.simulate` + a Python loop of `Localizer.odometry` / `.observations` per step, and
`Localizer.replay` (the loop in Rust) — timed in-process, best and median of N rounds, the
three runs taking turns within each round.

    python python/benchmarks/demo_vs_cli.py --objloc target/release/objloc [--runs 15] [--seed 1]

Build both optimized: `cargo build --release -p objloc` and
`MATURIN_PEP517_ARGS="--profile release" pip install ./python` (or both with the dev profile:
`target/debug/objloc` and `.ci/python-tests`' wheel; what matters is one profile for both). The
final errors of the three runs are printed too and must agree (same seed, same answer); the
script exits non-zero when they do not.
"""

import argparse
import json
import math
import statistics
import subprocess
import time

import objloc


def python_loop(seed, particles=None):
    ds = objloc.simulate(seed=seed)
    opts = {"filter": {"particles": particles}} if particles else None
    loc = objloc.Localizer.for_dataset(ds, seed=seed, options=opts)
    odo = ds.odometry
    for t, frame in enumerate(ds.frames):
        loc.odometry(min(odo[t, 0], frame.stamp), odo[t, 1], odo[t, 2], odo[t, 3])
        e = loc.observations(frame.stamp, frame)
    truth = ds.ground_truth[-1]
    return math.hypot(e.pose.x - truth[1], e.pose.y - truth[2])


def python_replay(seed, particles=None):
    ds = objloc.simulate(seed=seed)
    opts = {"filter": {"particles": particles}} if particles else None
    e = objloc.Localizer.for_dataset(ds, seed=seed, options=opts).replay(ds)[-1]
    truth = ds.ground_truth[-1]
    return math.hypot(e.pose.x - truth[1], e.pose.y - truth[2])


def cli(exe, seed, particles=None):
    cmd = [exe, "--quiet", "demo", "--json", "--seed", str(seed)]
    if particles:
        cmd += ["--particles", str(particles)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)["final_position_error_m"]


def timed_round_robin(rows, runs):
    """Each row once per round, `runs` rounds: a load that comes and goes on the machine falls
    on every row alike, not on whichever ran while it lasted."""
    times = {name: [] for name, _ in rows}
    values = {}
    for _ in range(runs):
        for name, f in rows:
            t0 = time.perf_counter()
            values[name] = f()
            times[name].append(time.perf_counter() - t0)
    return [(name, min(times[name]), statistics.median(times[name]), values[name]) for name, _ in rows]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--objloc", default="target/release/objloc", help="the CLI binary")
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--particles", type=int, default=None)
    a = ap.parse_args()
    rows = [
        ("objloc demo (CLI process)", lambda: cli(a.objloc, a.seed, a.particles)),
        ("python: loop per step", lambda: python_loop(a.seed, a.particles)),
        ("python: Localizer.replay", lambda: python_replay(a.seed, a.particles)),
    ]
    for _, f in rows:
        f()  # warm up (page cache, lazy imports)
    results = timed_round_robin(rows, a.runs)
    best_cli, median_cli = results[0][1], results[0][2]
    print(f"{'run':<28} {'best s':>8} {'median s':>9} {'best vs CLI':>12} {'median vs CLI':>14} {'final error m':>14}")
    for name, best, med, err in results:
        print(
            f"{name:<28} {best:8.3f} {med:9.3f} {100 * (best / best_cli - 1):+11.1f}% "
            f"{100 * (med / median_cli - 1):+13.1f}% {err:14.4f}"
        )
    errors = {round(err, 12) for *_, err in results}
    if len(errors) != 1:
        raise SystemExit(f"the runs disagree on the final error: {sorted(errors)}")


if __name__ == "__main__":
    main()
