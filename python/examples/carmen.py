"""Align consecutive scans of a CARMEN laser log with ICP and with the hybrid-map paper's
stochastic scan matching, from a perturbed initial guess, and compare with the relative pose
of the log's corrected laser poses (as `cargo run --example scanmatch_carmen` does).

    python python/examples/carmen.py [LOG] [--every 200] [--pairs 10]

LOG defaults to ../shared/data/laser/intel-corrected.log.gz (relative to the repository).
"""

import argparse
import math
import pathlib
import sys
import time

import objloc

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_LOG = REPO.parent / "shared" / "data" / "laser" / "intel-corrected.log.gz"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", nargs="?", default=str(DEFAULT_LOG))
    ap.add_argument("--every", type=int, default=200, help="take a pair every N scans")
    ap.add_argument("--pairs", type=int, default=10)
    ap.add_argument("--methods", default="icp-p2p,icp-p2l,ssm-tuned")
    a = ap.parse_args()
    if not pathlib.Path(a.log).exists():
        sys.exit(f"{a.log}: absent (the shared data lives in ../shared/data)")

    log = objloc.load_carmen(a.log)
    print(log)
    methods = a.methods.split(",")
    errors = {m: [] for m in methods}
    for k in range(0, len(log) - 1, a.every)[: a.pairs]:
        ref, cur = log[k], log[k + 1]
        truth = ref.laser_pose.between(cur.laser_pose)
        initial = truth.compose(objloc.Pose(0.2, -0.1, math.radians(10)))
        for m in methods:
            t0 = time.perf_counter()
            r = objloc.scanmatch.align(ref, cur, method=m, initial=initial, seed=k)
            ms = (time.perf_counter() - t0) * 1e3
            e = truth.between(r.pose)
            errors[m].append((math.hypot(e.x, e.y), abs(math.degrees(e.theta))))
            print(f"scans {k:5d}->{k + 1:<5d} {m:<10} error {errors[m][-1][0]:.3f} m {errors[m][-1][1]:5.2f}°"
                  f"  confidence {r.confidence:.2f}  {ms:6.1f} ms")
    for m, e in errors.items():
        ok = sum(1 for d, t in e if d < 0.1 and t < 2.0)
        print(f"{m:<10} {ok}/{len(e)} pairs within 0.1 m and 2°")


if __name__ == "__main__":
    main()
