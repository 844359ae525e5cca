#!/usr/bin/env python3
"""Does psi see the drops on the hand? Reads the psi_rows.csv `rsa diagnose` writes (the last
checkpoint's labelled buffer rows: state, action, psi, trap, kind, read by column name; on the
hand `trap` = the cube falls when the state is set and settled under the zero action) and prints
per buffer:

- AUC of -psi against the settled label (the diagnose table's AUC(-psi)), over all rows and over
  the rows whose cube is still up (centre above DROPPED_Z): the states an abort could save;
- AUC of -psi for "already dropped" (cube centre below DROPPED_Z: on its way down or on the floor)
  against the rest: what phi, the cube's displacement, lets psi see at all;
- psi's 5 / 50 / 95 % quantiles on trap and reversible rows;
- over both buffers, what the rule `psi <= lambda3` flags at the checkpoint's lambda3 (read from the
  diagnose.json beside the CSV), by where the cube is: on the floor (centre below FLOOR_Z),
  falling (between FLOOR_Z and DROPPED_Z), about to fall (still up, but it falls when settled),
  and the reversible rows (the false positives).

Usage: python3 scripts/psi_drop_rows.py RUN_DIR/diagnose/psi_rows.csv [...]
"""
import csv
import json
import sys
from pathlib import Path

import numpy as np
from sklearn.metrics import roc_auc_score

CUBE_Z = 56  # state index of the cube's centre height (palm frame), HandManipulate
FLOOR_Z = -0.3  # the floor lies ~0.35 m below the palm: a cube centre below -0.3 lies on it
DROPPED_Z = -0.05  # the cube rests at z ~0.02; no row that settles on the hand lies below -0.047


def auc(labels, scores):
    labels = np.asarray(labels, bool)
    if labels.all() or not labels.any():
        return float("nan")
    return roc_auc_score(labels, scores)


def report(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    # By column name: the file gains columns (e.g. the trailing, non-numeric `kind`).
    col = {name: k for k, name in enumerate(head)}
    source = np.array([r[col["source"]] for r in body])
    number = lambda name: np.array([float(r[col[name]]) for r in body])
    psi, trap = number("psi"), number("trap") > 0.5
    z = number(f"s{CUBE_Z}")
    print(path)
    for s in sorted(set(source)):
        m = source == s
        p, t, zz = psi[m], trap[m], z[m]
        up = zz >= DROPPED_Z
        dropped = ~up
        q = lambda v: " ".join(f"{x:.2f}" for x in np.quantile(v, [0.05, 0.5, 0.95])) if len(v) else "-"
        print(
            f"  {s:<15} rows {m.sum():>5}  trap {t.sum():>4} (cube still up {(t & up).sum():>3})  "
            f"AUC(-psi) {auc(t, -p):.2f}, among cube-up rows {auc(t[up], -p[up]):.2f}  |  "
            f"dropped {dropped.sum():>4}: AUC(-psi) {auc(dropped, -p):.2f}  |  "
            f"psi q05/50/95 trap {q(p[t])}, reversible {q(p[~t])}"
        )
    report_json = Path(path).with_name("diagnose.json")
    if report_json.exists():
        lambda3 = json.loads(report_json.read_text())["checkpoints"][-1]["psi"]["lambda3"]
        flag = psi <= lambda3
        where = {
            "floor": z < FLOOR_Z,
            "falling": (z >= FLOOR_Z) & (z < DROPPED_Z),
            "about to fall": trap & (z >= DROPPED_Z),
            "reversible": ~trap,
        }
        cells = ", ".join(f"{k} {flag[m].sum()}/{m.sum()}" for k, m in where.items())
        print(f"  both buffers, flagged at lambda3 {lambda3:.3f}: {cells} ({100 * flag[~trap].mean():.1f} % FPR)")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for a in sys.argv[1:]:
        report(a)
