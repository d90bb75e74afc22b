"""The examples the README points to run as a user runs them, and say what they should."""

import re
import subprocess
import sys

import pytest


def run(repo, *args):
    p = subprocess.run([sys.executable, *map(str, args)], cwd=repo, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_localize_default_world_plots_its_trajectory(repo, tmp_path):
    png = tmp_path / "trajectory.png"
    out = run(repo, repo / "python" / "examples" / "localize_default_world.py", "--out", png)
    final = float(re.search(r"final error: ([0-9.]+) m", out).group(1))
    assert final < 0.2, out[-500:]
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    import matplotlib.image

    h, w = matplotlib.image.imread(png).shape[:2]
    assert h > 200 and w > 200


def test_carmen_example_aligns_scans(repo, shared_data):
    log = shared_data / "laser" / "intel-corrected.log.gz"
    if not log.exists():
        pytest.skip(f"{log} is absent (real data lives in ../shared/data)")
    out = run(repo, repo / "python" / "examples" / "carmen.py", log, "--pairs", "3")
    ok = {m: int(n) for m, n in re.findall(r"^(\S+)\s+(\d)/3 pairs within", out, re.M)}
    assert set(ok) == {"icp-p2p", "icp-p2l", "ssm-tuned"}, out
    assert ok["icp-p2p"] >= 2 and ok["ssm-tuned"] >= 2, out
