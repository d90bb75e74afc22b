#!/usr/bin/env python3
"""Cross-checks objloc-pvhk against libigl and scipy on meshes the Rust test wrote.

Usage: check_against_libigl.py DIR
DIR holds NAME.obj and NAME.json pairs written by tests/libigl_reference.rs. For each mesh:
  - L   vs -igl.cotmatrix(V, F)           (objloc's L is positive semi-definite)
  - M   vs igl.massmatrix(V, F, BARYCENTRIC) and (VORONOI)
  - the outer boundary loop vs igl.boundary_loop(F) (the longest loop; the meshes are
    chosen so that it is the outer one), as cyclic sequences in the same direction
  - heat: n implicit-Euler steps (M + dt L) u_k = M u_{k-1}, M u_0 = e_s, with scipy's spsolve
Prints one line per check and "N passed, M failed"; exits 1 on any failure.
Install: pip install libigl==2.6.1 scipy==1.16.3 numpy==2.3.5
"""
import json
import sys
from pathlib import Path

import igl
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def read_obj(path):
    v, f = [], []
    for line in Path(path).read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            f.append([int(x.split("/")[0]) - 1 for x in parts[1:4]])
    return np.array(v, dtype=np.float64), np.array(f, dtype=np.int64)


def same_cycle(a, b):
    if len(a) != len(b) or not a:
        return False
    try:
        k = b.index(a[0])
    except ValueError:
        return False
    return b[k:] + b[:k] == a


def main(directory):
    passed, failed = 0, 0

    def check(name, ok, detail):
        nonlocal passed, failed
        print(f"{'ok  ' if ok else 'FAIL'} {name}: {detail}")
        passed, failed = passed + ok, failed + (not ok)

    for obj in sorted(Path(directory).glob("*.obj")):
        ours = json.loads(obj.with_suffix(".json").read_text())
        V, F = read_obj(obj)
        n = V.shape[0]
        rows, cols, vals = zip(*ours["stiffness"])
        L = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
        L_igl = -igl.cotmatrix(V, F)
        scale = abs(L_igl).max()
        err = abs(L - L_igl).max() / scale
        check(f"{obj.stem} cotmatrix", err < 1e-10, f"max rel diff {err:.2e} (n = {n})")
        for key, kind in (("mass_barycentric", igl.MASSMATRIX_TYPE_BARYCENTRIC), ("mass_voronoi", igl.MASSMATRIX_TYPE_VORONOI)):
            m_igl = igl.massmatrix(V, F, kind).diagonal()
            err = np.max(np.abs(np.array(ours[key]) - m_igl)) / np.max(m_igl)
            check(f"{obj.stem} {key}", err < 1e-10, f"max rel diff {err:.2e}")
        loop_igl = [int(i) for i in igl.boundary_loop(F)]
        ok = same_cycle(ours["outer_loop"], loop_igl)
        direction = "same direction"
        if not ok and same_cycle(ours["outer_loop"], loop_igl[::-1]):
            direction = "reversed"
        check(f"{obj.stem} boundary_loop", ok, f"{len(ours['outer_loop'])} vs {len(loop_igl)} vertices, {direction}")
        h = ours["heat"]
        M = sp.diags(np.array(ours["mass_barycentric"]))
        A = (M + h["dt"] * L_igl).tocsc()
        u = np.zeros(n)
        u[h["source"]] = 1.0
        u = spla.spsolve(A, u)
        for _ in range(h["steps"] - 1):
            u = spla.spsolve(A, M @ u)
        err = np.max(np.abs(np.array(h["u"]) - u)) / np.max(np.abs(u))
        check(f"{obj.stem} heat ({h['steps']} steps)", err < 1e-9, f"max rel diff {err:.2e}")
    if passed + failed == 0:
        print(f"no meshes in {directory}")
        failed = 1
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
