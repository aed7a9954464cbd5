"""TOPP-RA (the `toppra` package, Pham & Pham 2018) on the moves of cutsim's motion.csv.

For every move of each `<object>.motion.csv` given: the same sampled path (a straight move's joints
and the tip's distance along its segment, at the samples' shares of the move; a joint move's two
ends, a line in joint space), the same limits (the arm's and positioner's speeds and
accelerations, the cut speed and acceleration on the tip), from rest to rest. It prints, per
object, the cycle time both ways and the range of the per-move ratio cutsim / TOPP-RA, and checks
every move against the bounds given. It also checks the finite differences of every sample.

    python compare.py --limits limits.json [--low 0.99] [--high 1.05] A.motion.csv ...

limits.json: {"speed": [8 rad/s], "accel": [8 rad/s²], "cut_speed": m/s, "cut_accel": m/s²},
with null for an axis the cell does not have.
"""

import argparse
import csv
import json
import math
import sys

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ta.setup_logging("WARNING")

STRAIGHT = {"cut", "back", "plunge", "retract"}


def moves(rows):
    """(kind, samples) of each move: its samples, the last sample of the move before first."""
    out, current, start = [], None, rows[0]
    for row in rows[1:]:
        if current is None or row["segment"] != current[1][-1]["segment"]:
            current = (row["kind"], [start, row])
            out.append(current)
        else:
            current[1].append(row)
        start = row
    return out


def toppra_duration(ss, points, vlim, alim, scales=(1.0,)):
    """TOPP-RA's duration of the path; the path parameter is scaled by each of `scales` in turn
    until TOPP-RA's solver succeeds (a reparametrization leaves the time-optimal duration as it is,
    but TOPP-RA's numerics fail on some short moves with one scale and not another)."""
    for scale in scales:
        duration = toppra_once(ss * scale, points, vlim, alim)
        if duration is not None:
            return duration, scale != scales[0]
    raise RuntimeError(f"TOPP-RA found no parametrization at any of the scales {scales}")


def toppra_once(ss, points, vlim, alim):
    path = ta.SplineInterpolator(ss, points, bc_type="natural")
    vel = constraint.JointVelocityConstraint(np.column_stack([-vlim, vlim]))
    # Collocation: the constraints at the grid points, as cutsim's own pass (TOPP-RA's default,
    # interpolation, fails numerically on some short moves here).
    acc = constraint.JointAccelerationConstraint(
        np.column_stack([-alim, alim]), discretization_scheme=constraint.DiscretizationType.Collocation
    )
    instance = algo.TOPPRA([vel, acc], path, parametrizer="ParametrizeConstAccel")
    trajectory = instance.compute_trajectory(0, 0)
    return None if trajectory is None else trajectory.duration


def compare(file, limits, low, high):
    rows = list(csv.DictReader(open(file)))
    for r in rows:
        for key in list(r):
            if key not in ("kind",):
                r[key] = float(r[key]) if key != "segment" else int(r[key])
    speed = np.array([math.inf if v is None else v for v in limits["speed"]])
    accel = np.array([math.inf if v is None else v for v in limits["accel"]])
    ratios, ours, theirs, failures = [], 0.0, 0.0, []
    # The straight moves' time with exact stops, and at their speed limits with no stop at all
    # (each step at its slowest coordinate's speed): what blending through zones could save at most.
    stopped, unstopped = 0.0, 0.0
    rescaled = 0
    for kind, samples in moves(rows):
        duration = samples[-1]["time_s"] - samples[0]["time_s"]
        q = np.array([[s["q%d" % j] for j in range(1, 9)] for s in samples])
        if kind in STRAIGHT:
            tip = np.array([[s["tip_x"], s["tip_y"], s["tip_z"]] for s in samples])
            along = np.linalg.norm(tip - tip[0], axis=1)
            if along[-1] <= 0:
                continue
            ss = along / along[-1]
            # Failing the share of the move, the tip's travel in millimetres.
            scales = (1.0, 1e3 * along[-1])
            points = np.column_stack([q[:, :6], along])
            vlim = np.append(speed[:6], limits["cut_speed"])
            alim = np.append(accel[:6], limits["cut_accel"])
            # A coordinate that does not move bounds nothing (and TOPP-RA's solver can fail on
            # its all-zero constraint rows).
            moving = [j for j in range(7) if np.ptp(points[:, j]) > 0]
            points, vlim, alim = points[:, moving], vlim[moving], alim[moving]
            stopped += duration
            unstopped += float(np.sum(np.max(np.abs(np.diff(points, axis=0)) / vlim, axis=1)))
        else:
            moving = [j for j in range(8) if q[-1, j] != q[0, j]]
            if not moving:
                continue
            ss = np.array([0.0, 1.0])
            scales = (1.0,)
            points = q[[0, -1]][:, moving]
            vlim, alim = speed[moving], accel[moving]
        reference, retried = toppra_duration(ss, points, vlim, alim, scales)
        rescaled += retried
        ratio = duration / reference
        ratios.append((ratio, kind))
        ours += duration
        theirs += reference
        if not (low <= ratio <= high):
            failures.append(f"{file}: {kind} move ending at {samples[-1]['time_s']:.3f} s: "
                            f"{duration:.4f} s against TOPP-RA's {reference:.4f} s ({ratio:.4f}x)")
    # Finite differences of every sample, the ends at rest.
    t = np.array([r["time_s"] for r in rows])
    q = np.array([[r["q%d" % j] for j in range(1, 9)] for r in rows])
    dt = np.diff(t)
    keep = dt > 0
    v = np.diff(q, axis=0)[keep] / dt[keep, None]
    dt = dt[keep]
    v_all = np.vstack([np.zeros(8), v, np.zeros(8)])
    dt_all = np.concatenate([[0.0], dt, [0.0]])
    a = np.diff(v_all, axis=0) / (0.5 * (dt_all[1:] + dt_all[:-1]))[:, None]
    speed_ratio = float(np.max(np.abs(v) / speed))
    accel_ratio = float(np.max(np.abs(a) / accel))
    straight = [r for r, k in ratios if k in STRAIGHT]
    joint = [r for r, k in ratios if k not in STRAIGHT]
    print(f"{file}: cycle {ours:.2f} s, TOPP-RA {theirs:.2f} s ({ours / theirs:.4f}x); "
          f"straight moves {len(straight)} at {min(straight, default=1):.4f}-{max(straight, default=1):.4f}x, "
          f"joint moves {len(joint)} at {min(joint, default=1):.4f}-{max(joint, default=1):.4f}x; "
          f"finite differences: speed {speed_ratio:.6f}, acceleration {accel_ratio:.6f} of the limits; "
          f"straight moves {stopped:.2f} s with exact stops, {unstopped:.2f} s at their speed limits without; "
          f"{rescaled} moves parametrized by the tip's travel in mm")
    if speed_ratio > 1.01 or accel_ratio > 1.01:
        failures.append(f"{file}: finite differences at {speed_ratio:.4f} (speed) and "
                        f"{accel_ratio:.4f} (acceleration) of the limits")
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--limits", required=True)
    parser.add_argument("--low", type=float, default=0.99)
    parser.add_argument("--high", type=float, default=1.05)
    parser.add_argument("motion", nargs="+")
    args = parser.parse_args()
    limits = json.load(open(args.limits))
    failures = []
    for file in args.motion:
        failures += compare(file, limits, args.low, args.high)
    for f in failures[:20]:
        print(f, file=sys.stderr)
    if failures:
        print(f"{len(failures)} moves or files outside the bounds", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
