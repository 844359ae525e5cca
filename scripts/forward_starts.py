#!/usr/bin/env python3
"""Where do the forward rollouts of a HandManipulate run start? Reads a run's events.jsonl (every
`phase_switch` to the forward phase logs the state it starts from) and compares each start with
rho_0's start (the first one logged, taken right after the env's reset):

- the cube's distance from its rho_0 place on the palm (state 54..56, palm frame, metres);
- the cube's tilt: the angle between the palm's normal and the cube axis nearest to it (a face up is
  0 whatever the z rotation, which rho_0 itself draws at random; state 57..60, quaternion w, x, y, z);
- the hand's joint distance from its rho_0 pose (L2 over the 24 joint angles, state 0..23, rad).

Prints, per run, the forward starts by why the forward phase began (Eq. 2's informative state,
`t_reset`, and the first start after a manual reset, which follows a reset phase from rho_0; in
brackets how many of them are rho_0-like, see below), the
quantiles of the three measures, and the share of starts within 1 cm and 10 degrees, and within 2 cm
and 20 degrees, of rho_0's cube (starts an evaluation episode could have, up to the z rotation and
the fingers), and within 1 cm, 10 degrees and 0.3 rad of rho_0's joints (rho_0-like: rho_0 itself
moves each joint by up to 0.02 rad and the cube by up to 3 mm). Evaluation episodes all start at
rho_0.

Usage: python3 scripts/forward_starts.py RUN_DIR [RUN_DIR ...] [--from STEP] [--to STEP]
"""
import argparse
import json
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation  # installed with scikit-learn (make deps)

JOINTS = slice(0, 24)
CUBE_POS = slice(54, 57)
CUBE_QUAT = slice(57, 61)


def tilt_deg(q):
    """Angle between the palm normal (z) and the cube axis nearest to it, in degrees."""
    w, x, y, z = q
    # row 2 of the rotation matrix: the z components of the cube's x, y, z axes (scipy: x, y, z, w)
    row = Rotation.from_quat([x, y, z, w]).as_matrix()[2]
    return float(np.degrees(np.arccos(np.clip(np.abs(row).max(), 0.0, 1.0))))


def starts(run, lo, hi):
    """(step, reason, state) of every forward start, and rho_0's state."""
    out, rho0, after_reset = [], None, False
    for line in (Path(run) / "events.jsonl").open():
        e = json.loads(line)
        if e["event"] == "manual_reset":
            after_reset = True
        if e["event"] != "phase_switch" or e.get("to") != "forward" or "state" not in e:
            continue
        s = np.asarray(e["state"], dtype=np.float64)
        if rho0 is None:
            rho0 = s
        reason = "first after a manual reset" if after_reset else e["reason"]
        after_reset = False
        if lo <= e["step"] <= hi:
            out.append((e["step"], reason, s))
    return out, rho0


def q(v):
    return " / ".join(f"{x:.3g}" for x in np.quantile(v, [0.1, 0.5, 0.9]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from", dest="lo", type=int, default=0)
    ap.add_argument("--to", dest="hi", type=int, default=10**12)
    a = ap.parse_args()
    print("| run | forward starts by reason (of them rho_0-like) | cube from its rho_0 place, m: 10/50/90 % | cube tilt, deg | joints from rho_0, rad | within 1 cm, 10 deg / 2 cm, 20 deg / rho_0-like |")
    print("|---|---|---|---|---|---|")
    for run in a.runs:
        st, rho0 = starts(run, a.lo, a.hi)
        if not st:
            print(f"| {run} | no forward start logged in the window |||||")
            continue
        reasons = Counter(r for _, r, _ in st)
        pos = np.array([np.linalg.norm(s[CUBE_POS] - rho0[CUBE_POS]) for _, _, s in st])
        tilt = np.array([tilt_deg(s[CUBE_QUAT]) for _, _, s in st])
        joints = np.array([np.linalg.norm(s[JOINTS] - rho0[JOINTS]) for _, _, s in st])
        near = np.mean((pos < 0.01) & (tilt < 10.0))
        nearish = np.mean((pos < 0.02) & (tilt < 20.0))
        like = np.mean((pos < 0.01) & (tilt < 10.0) & (joints < 0.3))
        like_by = Counter(r for (_, r, _), ok in zip(st, (pos < 0.01) & (tilt < 10.0) & (joints < 0.3)) if ok)
        why = ", ".join(f"{k} {v} ({like_by[k]})" for k, v in reasons.most_common())
        print(f"| {run} | {len(st)} ({why}) | {q(pos)} | {q(tilt)} | {q(joints)} | {100 * near:.0f} % / {100 * nearish:.0f} % / {100 * like:.1f} % |")


if __name__ == "__main__":
    main()
