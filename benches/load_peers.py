#!/usr/bin/env python3
"""Time trimesh.load against cutsim's load + prepare on the same file, in one sitting.

    python3 -m venv /tmp/peers && /tmp/peers/bin/pip install numpy trimesh
    cargo bench --bench load            # writes target/bench-inputs/icosphere_8.obj (and the other formats)
    cargo build --release
    /tmp/peers/bin/python benches/load_peers.py [MESH] [--reps N]

MESH defaults to target/bench-inputs/icosphere_8.obj, the mesh of
trimesh.creation.icosphere(subdivisions=8) (1,310,720 triangles). Prints one JSON object:
  trimesh_load_ms   median wall time of trimesh.load(MESH) (it merges vertices, as cutsim welds),
  cutsim_load_ms    median of cutsim's own load_ms (read + parse + weld + repair + volume) from
                    `cutsim eval MESH --no-robot`, each run a fresh process,
  ratio             trimesh_load_ms / cutsim_load_ms,
  cutsim_peak_rss_mb and bytes_per_triangle: the largest resident set of those eval runs
                    (the whole --no-robot pipeline: load, plane, cut), from GNU time's %M
                    (`apt-get install time`). Not from this process's wait4: a child forked from
                    Python reports Python's own resident set until it execs.
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import trimesh


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    parser = argparse.ArgumentParser()
    parser.add_argument("mesh", nargs="?", default=os.path.join(root, "target/bench-inputs/icosphere_8.obj"))
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--cutsim", default=os.path.join(root, "target/release/cutsim"))
    args = parser.parse_args()
    if not os.path.exists(args.mesh):
        raise SystemExit(f"{args.mesh} is missing: run `cargo bench --bench load` first (it writes it)")

    trimesh_ms = []
    triangles = 0
    for _ in range(args.reps):
        t0 = time.perf_counter()
        mesh = trimesh.load(args.mesh)
        trimesh_ms.append((time.perf_counter() - t0) * 1e3)
        triangles = len(mesh.faces)

    cutsim_ms, peak_kb = [], 0
    for _ in range(args.reps):
        with tempfile.TemporaryDirectory() as out:
            rss = os.path.join(out, "rss")
            command = ["/usr/bin/time", "-f", "%M", "-o", rss, args.cutsim, "eval", args.mesh, "--no-robot"]
            subprocess.run(command + ["--quiet", "--out", out], check=True, stderr=subprocess.DEVNULL)
            with open(rss) as f:
                peak_kb = max(peak_kb, int(f.read().split()[-1]))
            with open(os.path.join(out, "metrics.json")) as f:
                row = json.load(f)["objects"][0]
            cutsim_ms.append(row["load_ms"])

    t, c = statistics.median(trimesh_ms), statistics.median(cutsim_ms)
    print(json.dumps({
        "mesh": args.mesh,
        "triangles": triangles,
        "trimesh_version": trimesh.__version__,
        "trimesh_load_ms": round(t, 1),
        "cutsim_load_ms": round(c, 1),
        "ratio": round(t / c, 2),
        "cutsim_peak_rss_mb": round(peak_kb / 1024, 1),
        "bytes_per_triangle": round(peak_kb * 1024 / max(triangles, 1), 1),
    }, indent=2))


if __name__ == "__main__":
    main()
