"""Localize globally in the embedded default world (what `objloc demo` does) and save the
trajectory plot: the map's objects, the ground truth, the estimate and the final particles.

    python python/examples/localize_default_world.py [--seed 1] [--out trajectory.png]
"""

import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import objloc  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="trajectory.png")
    a = ap.parse_args()

    ds = objloc.simulate(seed=a.seed)  # the default world, as `objloc demo --seed N`
    loc = objloc.Localizer.for_dataset(ds, seed=a.seed)
    print(ds, loc, sep="\n")

    odo, truth = ds.odometry, ds.ground_truth
    est = []
    for t, frame in enumerate(ds.frames):
        # a dataset pairs one odometry pose with each frame; its stamp may trail the frame's
        loc.odometry(min(odo[t, 0], frame.stamp), *odo[t, 1:])
        e = loc.observations(frame.stamp, frame)
        est.append(e.pose.as_tuple())
        err = math.hypot(e.pose.x - truth[t, 1], e.pose.y - truth[t, 2])
        print(f"{t:4d} {len(frame):3d} obs  {e.pose!r:40}  error {err:6.3f} m  {e.health!r}")
    est = np.array(est)
    particles = loc.particles()
    final = math.hypot(*(est[-1, :2] - truth[-1, 1:3]))
    print(f"final error: {final:.3f} m")

    fig, ax = plt.subplots(figsize=(8, 6.5))
    (x0, y0), (x1, y1) = ds.map.bounds
    ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, color="0.3"))
    obj = ds.map.positions
    ax.scatter(obj[:, 0], obj[:, 1], marker="s", s=60, color="0.4", label="map objects")
    for o in ds.map.objects:
        ax.annotate(o["class"], (o["x"], o["y"]), fontsize=7, xytext=(4, 4), textcoords="offset points")
    ax.scatter(particles[:, 0], particles[:, 1], s=2, alpha=0.3, color="tab:blue", label="particles (final)")
    ax.plot(truth[:, 1], truth[:, 2], color="tab:green", lw=2, label="ground truth")
    ax.plot(est[:, 0], est[:, 1], color="tab:red", lw=1.2, marker=".", ms=3, label="estimate")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"objloc: global localization in the default world (seed {a.seed}), final error {final:.2f} m")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
