#!/usr/bin/env python3
"""cutsim.cut against trimesh's slice_plane(cap=True) twice (both halves), in one process.

    python python/bench/cut_vs_trimesh.py [--reps 7]

On the bunny (objects/bunny.obj) and the 1.31M-triangle icosphere (trimesh.creation.icosphere(8)),
each cut through the mesh's centre of mass with the normal (1, 2, 3): the time of
cutsim.cut(m.vertices, m.faces, plane), arrays in and out and the repair it does first included,
and of m.slice_plane(...) for each side; and of cutsim.cut(solid, plane) on a cutsim.Solid prepared
beforehand (the repair skipped, as for many planes through one object). Prints one JSON object of
medians (ms) and ratios.
"""
import argparse
import json
import pathlib
import statistics
import time

import numpy as np
import trimesh

import cutsim

ROOT = pathlib.Path(__file__).resolve().parents[2]


def median_ms(fn, reps):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def compare(m, reps):
    n = np.array([1.0, 2.0, 3.0])
    n /= np.linalg.norm(n)
    d = float(n @ m.center_mass)
    origin = n * d

    def with_trimesh():
        m.slice_plane(origin, n, cap=True)
        m.slice_plane(origin, -n, cap=True)

    def with_cutsim():
        cutsim.cut(m.vertices, m.faces, (n, d))

    solid = cutsim.Solid(m.vertices, m.faces)

    def prepared():
        cutsim.cut(solid, plane=(n, d))

    with_cutsim()  # warm: the first call pages the arrays in
    ours = median_ms(with_cutsim, reps)
    theirs = median_ms(with_trimesh, reps)
    again = median_ms(prepared, reps)
    return {"triangles": len(m.faces), "cutsim_ms": round(ours, 2), "trimesh_ms": round(theirs, 2),
            "ratio": round(theirs / ours, 2), "solid_cut_ms": round(again, 2),
            "solid_ratio": round(theirs / again, 2)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=7)
    a = ap.parse_args()
    bunny = trimesh.load(ROOT / "objects" / "bunny.obj", force="mesh")
    sphere = trimesh.creation.icosphere(subdivisions=8)
    print(json.dumps({"bunny": compare(bunny, a.reps), "icosphere_8": compare(sphere, max(3, a.reps // 2))}))


if __name__ == "__main__":
    main()
