#!/usr/bin/env python3
"""How well can reachability be ranked at all? For runs diagnosed by `rsa diagnose`, compare the
AUC of the run's I(s, g) against the greedy policy's outcomes with reference rankings computed
from the same pairs (RUN/diagnose/reachability_pairs.csv):

  - euclid:   -||m(s) - g||
  - geodesic: -shortest path from m(s) to g on the maze floor (pit openings count as walls),
              on a 2.5 cm grid; needs the point-maze map (the run's config.toml or the default)
  - cv-knn:   5-fold cross-validated k-nearest-neighbour vote on (m(s), g) fitted to the
              outcomes themselves (scikit-learn): how predictable the truth is from the pair
  - cv-geo:   5-fold cross-validated logistic regression on (geodesic, euclid): the best a
              distance-based I could do on these pairs
  - cv-pair:  5-fold cross-validated L2 logistic regression (C = 1) on the default logistic SIE's
              pair features (5 x 3 normalised RBF grid over the maze, sigma 0.6 cells: bias,
              marginals, product), fitted to the outcomes: what that feature class can rank

Usage: python3 scripts/reachability_references.py RUN_DIR [RUN_DIR ...]
Prints one row per run and checkpoint; the last block gives mean and std per column.
"""
import csv
import heapq
import math
import sys
from pathlib import Path

import numpy as np

try:
    import tomllib
except ImportError:  # pragma: no cover
    tomllib = None

DEFAULT_MAPS = {
    "point-imaze": ["1111111", "1000001", "1110111", "1000001", "1111111"],
    "point-imaze-trap": ["1111111", "1t00001", "1110111", "10000t1", "1111111"],
}


def auc(score, y):
    score, y = np.asarray(score, float), np.asarray(y, bool)
    pos, neg = score[y], score[~y]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    order = np.argsort(np.concatenate([pos, neg]), kind="mergesort")
    allv = np.concatenate([pos, neg])[order]
    ranks = np.empty(len(allv))
    i = 0
    while i < len(allv):  # average ranks over ties
        j = i
        while j + 1 < len(allv) and allv[j + 1] == allv[i]:
            j += 1
        ranks[i : j + 1] = (i + j) / 2 + 1
        i = j + 1
    r = np.empty(len(allv))
    r[order] = ranks
    return (r[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg))


def run_map(run):
    kind, rows, cell, pit = "point-imaze-trap", None, 1.0, 0.6
    cfg = run / "config.toml"
    if tomllib and cfg.exists():
        t = tomllib.loads(cfg.read_text())
        task = t.get("task", {})
        kind = task.get("kind", kind)
        rows = task.get("map")
        cell = task.get("cell_size", cell)
        pit = task.get("pit_size", pit)
    return rows or DEFAULT_MAPS.get(kind), cell, pit


class Geodesic:
    """Shortest floor paths on a grid of `res` over the maze interior (walls and pit openings
    blocked, the agent's radius kept clear of walls)."""

    def __init__(self, rows, cell, pit, res=0.025, radius=0.1):
        interior = [r[1:-1] for r in rows[1:-1]]
        self.h, self.w = len(interior) * cell, len(interior[0]) * cell
        self.res = res
        self.nx, self.ny = int(round(self.w / res)), int(round(self.h / res))
        free = np.zeros((self.nx, self.ny), bool)
        for ix in range(self.nx):
            for iy in range(self.ny):
                x, y = (ix + 0.5) * res, (iy + 0.5) * res
                free[ix, iy] = self._free(interior, cell, pit, radius, x, y)
        self.free = free
        self.cache = {}

    @staticmethod
    def _free(interior, cell, pit, radius, x, y):
        nrow = len(interior)
        for dx in (-radius, 0.0, radius):
            for dy in (-radius, 0.0, radius):
                px, py = x + dx, y + dy
                cx, cy = int(px // cell), int(py // cell)
                if not (0 <= cx < len(interior[0]) and 0 <= cy < nrow):
                    return False
                sym = interior[nrow - 1 - cy][cx]
                if sym == "1":
                    return False
        cx, cy = int(x // cell), int(y // cell)
        if interior[nrow - 1 - cy][cx] == "t":
            mx, my = (cx + 0.5) * cell, (cy + 0.5) * cell
            if abs(x - mx) < pit / 2 and abs(y - my) < pit / 2:
                return False
        return True

    def _cell(self, p):
        ix = min(max(int(p[0] / self.res), 0), self.nx - 1)
        iy = min(max(int(p[1] / self.res), 0), self.ny - 1)
        if self.free[ix, iy]:
            return ix, iy
        best = None  # nearest free cell (a goal or start touching a wall)
        for r in range(1, 12):
            for jx in range(ix - r, ix + r + 1):
                for jy in range(iy - r, iy + r + 1):
                    if 0 <= jx < self.nx and 0 <= jy < self.ny and self.free[jx, jy]:
                        d = (jx - ix) ** 2 + (jy - iy) ** 2
                        if best is None or d < best[0]:
                            best = (d, jx, jy)
            if best:
                return best[1], best[2]
        return ix, iy

    def field(self, g):
        key = self._cell(g)
        if key in self.cache:
            return self.cache[key]
        dist = np.full((self.nx, self.ny), np.inf)
        dist[key] = 0.0
        heap = [(0.0, key)]
        steps = [(dx, dy, self.res * math.hypot(dx, dy)) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
        while heap:
            d, (x, y) = heapq.heappop(heap)
            if d > dist[x, y]:
                continue
            for dx, dy, c in steps:
                u, v = x + dx, y + dy
                if 0 <= u < self.nx and 0 <= v < self.ny and self.free[u, v] and d + c < dist[u, v]:
                    dist[u, v] = d + c
                    heapq.heappush(heap, (d + c, (u, v)))
        self.cache[key] = dist
        return dist

    def __call__(self, s, g):
        return self.field(g)[self._cell(s)]


def rbf(x, low, high, centres, width=0.6):
    """Normalised RBF grid over 2-D points `x` (n x 2): `centres` per axis in the box [low, high],
    sigma = width x spacing per axis; rows sum to one (as `RbfGrid` with `normalize = true`)."""
    sp = [(high[d] - low[d]) / centres[d] for d in range(2)]
    cs = [[low[d] + (k + 0.5) * sp[d] for k in range(centres[d])] for d in range(2)]
    f = np.stack(
        [
            np.exp(-((x[:, 0] - cx) ** 2) / (2 * (width * sp[0]) ** 2) - ((x[:, 1] - cy) ** 2) / (2 * (width * sp[1]) ** 2))
            for cx in cs[0]
            for cy in cs[1]
        ],
        axis=1,
    )
    return f / np.maximum(f.sum(axis=1, keepdims=True), 1e-300)


def pair_features(s, g, low=(0.0, 0.0), high=(5.0, 3.0), centres=(5, 3), width=0.6):
    """The logistic SIE's default pair map of the sixth session: [1 | f(s) | f(g) | f(s) (x) f(g)]."""
    fs, fg = rbf(s, low, high, centres, width), rbf(g, low, high, centres, width)
    prod = (fs[:, :, None] * fg[:, None, :]).reshape(len(s), -1)
    return np.c_[np.ones(len(s)), fs, fg, prod]


def cv_scores(X, y, model, folds=5, seed=0):
    from sklearn.model_selection import StratifiedKFold

    y = np.asarray(y, int)
    if y.min() == y.max() or min(np.bincount(y)) < folds:
        return float("nan")
    out = np.zeros(len(y))
    for tr, te in StratifiedKFold(folds, shuffle=True, random_state=seed).split(X, y):
        m = model()
        m.fit(X[tr], y[tr])
        out[te] = m.predict_proba(X[te])[:, 1]
    return auc(out, y)


def main(runs):
    from sklearn.linear_model import LogisticRegression
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    cols = ["I", "euclid", "geodesic", "cv-knn", "cv-geo", "cv-pair"]
    print(f"{'run':48s} {'step':>6s} {'n':>4s} {'truth':>5s} " + " ".join(f"{c:>8s}" for c in cols))
    agg = {c: [] for c in cols}
    for run in map(Path, runs):
        f = run / "diagnose" / "reachability_pairs.csv"
        if not f.exists():
            print(f"{run}: no {f} (run `rsa diagnose {run}` with this build)", file=sys.stderr)
            continue
        rows, cell, pit = run_map(run)
        geo = Geodesic(rows, cell, pit) if rows else None
        by_step = {}
        with f.open() as fh:
            for r in csv.DictReader(fh):
                by_step.setdefault(int(r["env_step"]), []).append(r)
        for step, rs in sorted(by_step.items()):
            s = np.array([[float(r["s0"]), float(r["s1"])] for r in rs])
            g = np.array([[float(r["g0"]), float(r["g1"])] for r in rs])
            y = np.array([r["reached"] == "1" for r in rs])
            i = np.array([float(r["i"]) for r in rs])
            eu = np.linalg.norm(s - g, axis=1)
            row = {"I": auc(i, y), "euclid": auc(-eu, y)}
            if geo is not None:
                gd = np.array([geo(a, b) for a, b in zip(s, g)])
                gd = np.where(np.isfinite(gd), gd, 1e3)
                row["geodesic"] = auc(-gd, y)
                row["cv-geo"] = cv_scores(
                    np.c_[gd, eu], y, lambda: make_pipeline(StandardScaler(), LogisticRegression())
                )
            row["cv-pair"] = cv_scores(pair_features(s, g), y, lambda: LogisticRegression(C=1.0, max_iter=2000))
            row["cv-knn"] = cv_scores(np.c_[s, g], y, lambda: KNeighborsClassifier(15))
            for c in cols:
                agg[c].append(row.get(c, float("nan")))
            print(
                f"{str(run):48s} {step:6d} {len(rs):4d} {y.mean():5.2f} "
                + " ".join(f"{row.get(c, float('nan')):8.2f}" for c in cols)
            )
    print("mean +- std over the rows above:")
    print(" ".join(f"{c}: {np.nanmean(v):.2f} +- {np.nanstd(v):.2f}" for c, v in agg.items() if v))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1:])
