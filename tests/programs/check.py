"""Independent checks of cutsim's exported programs (run by tests/programs.rs).

usage: check.py MAX_LINES TRAJECTORIES FOLDER...

Every RAPID module (<object>.mod) is sampled to at most MAX_LINES lines (its declarations, moves
taken evenly, its end) and checked by rapidchecker, a RAPID grammar checker (about 20 ms a line,
so the modules are checked in parallel). The TRAJECTORIES smallest trajectories of each folder
(<object>.trajectory.yaml; 0: all) are loaded with PyYAML and compared with the object's
motion.csv: one point per sample, the joint positions and the times as printed. (PyYAML reads
about 1 MB/s, and a folder of the shipped objects holds some 200 MB of trajectories; the Rust
replay reads every one of them.)
"""

import csv
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import yaml
from rapidchecker.cli import check_file

Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def sampled(text: str, max_lines: int) -> str:
    """The module with its move lines taken evenly so that it has at most max_lines lines."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "ConfL \\On;") + 1
    head, body, tail = lines[:start], lines[start:-2], lines[-2:]
    room = max(max_lines - len(head) - len(tail), 1)
    if len(body) > room:
        step = len(body) / room
        body = [body[int(k * step)] for k in range(room)]
    return "\n".join(head + body + tail) + "\n"


def check_module(args: tuple[Path, int]) -> list[str]:
    path, max_lines = args
    errors = check_file(sampled(path.read_text(), max_lines))
    return [f"{path.name}: {e}" for e in errors]


def check_trajectory(path: Path) -> list[str]:
    message = yaml.load(path.read_text(), Loader=Loader)
    motion = path.with_name(path.name.replace(".trajectory.yaml", ".motion.csv"))
    with motion.open() as f:
        rows = list(csv.DictReader(f))
    names = message["joint_names"]
    points = message["points"]
    if len(points) != len(rows):
        return [f"{path.name}: {len(points)} points, {len(rows)} samples in {motion.name}"]
    errors = []
    for k, (point, row) in enumerate(zip(points, rows)):
        planned = [float(row[f"q{j + 1}"]) for j in range(len(names))]
        worst = max(abs(a - b) for a, b in zip(point["positions"], planned))
        t = point["time_from_start"]
        time = t["sec"] + t["nanosec"] * 1e-9
        for key in ("velocities", "accelerations"):
            if len(point[key]) != len(names):
                errors.append(f"{path.name} point {k}: {len(point[key])} {key}")
        if worst > 0.5e-9 + 1e-12 or abs(time - float(row["time_s"])) > 0.5e-9 + 1e-12:
            errors.append(f"{path.name} point {k}: positions off by {worst:e} rad, time {time} s for {row['time_s']}")
            break
    return errors


def main() -> int:
    max_lines, count = int(sys.argv[1]), int(sys.argv[2])
    folders = [Path(f) for f in sys.argv[3:]]
    modules = sorted(m for folder in folders for m in folder.glob("*.mod"))
    trajectories = []
    for folder in folders:
        found = sorted(folder.glob("*.trajectory.yaml"), key=lambda p: (p.stat().st_size, p.name))
        trajectories += found[:count] if count else found
    errors: list[str] = []
    with ProcessPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for found in pool.map(check_module, [(m, max_lines) for m in modules]):
            errors += found
    for path in trajectories:
        errors += check_trajectory(path)
    print(f"{len(modules)} RAPID modules, {len(trajectories)} trajectories checked")
    if not modules or not trajectories:
        errors.append("no module or no trajectory found")
    for error in errors:
        print(error)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
