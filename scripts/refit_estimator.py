#!/usr/bin/env python3
"""Is it I's model or I's data? Refit estimators offline on the pairs a run's I was fitted to at
its last checkpoint (RUN/diagnose/estimator_pairs.csv, written by `rsa diagnose`) and score them
against the greedy policy's outcomes at that checkpoint (RUN/diagnose/reachability_pairs.csv).

Columns (AUC against the truth pairs):
  - I:          the run's own I at the checkpoint
  - V:          the forward critic's value V(s, g) of the truth pairs (column v), as a ranking
  - logit:      L2 logistic regression (C = 1, penalised bias as ours) on the default features of
                the point maze: [1 | f(m(s)) | f(g) | f(m(s)) (x) f(g) | h(m(s) - g)], f the 5 x 3
                normalised RBF grid on [0, 5] x [0, 3], h the 10 x 6 one on [-5, 5] x [-3, 3]
                (width 0.6 spacings): should reproduce I
  - knnK:       k-nearest-neighbour mean label on (m(s), g), k = K
  - hgb:        gradient-boosted trees on (m(s), g, m(s) - g, |m(s) - g|)
  - logit-rec:  `logit` with the pairs weighted by recency, exp(-(n - 1 - order) / (n / 3))
  - logit+V:    `logit` with the forward critic's V(s, g) / 10 as one more feature (column v)
  - cov:        share of truth pairs with >= 5 fitted pairs within 0.5 (Euclidean, in (m(s), g))
  - I-cov, I-unc: the run's I on the covered and on the other truth pairs
Point-maze runs only (m(s) = state[0:2], 2-D goals).

Usage: python3 scripts/refit_estimator.py RUN_DIR [RUN_DIR ...]
"""
import csv
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reachability_references import auc, rbf  # noqa: E402


def default_features(s, g):
    fs, fg = rbf(s, (0, 0), (5, 3), (5, 3)), rbf(g, (0, 0), (5, 3), (5, 3))
    prod = (fs[:, :, None] * fg[:, None, :]).reshape(len(s), -1)
    return np.c_[np.ones(len(s)), fs, fg, prod, rbf(s - g, (-5, -3), (5, 3), (10, 6))]


def read(path, cols):
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    return rows, {c: np.array([float(r[c]) for r in rows]) for c in cols}


def run_pairs(d, fit_cols):
    """A run's `rsa diagnose` pairs at its last checkpoint: the estimator's own pairs (columns
    `fit_cols` of estimator_pairs.csv) and the truth pairs of that step with their (s, g, reached)."""
    fit_rows, fit = read(d / "estimator_pairs.csv", fit_cols)
    step = int(fit["env_step"][0])
    truth_rows, _ = read(d / "reachability_pairs.csv", ["env_step"])
    truth_rows = [r for r in truth_rows if int(r["env_step"]) == step]
    s = np.array([[float(r["s0"]), float(r["s1"])] for r in truth_rows])
    g = np.array([[float(r["g0"]), float(r["g1"])] for r in truth_rows])
    y = np.array([r["reached"] == "1" for r in truth_rows])
    return fit_rows, fit, truth_rows, s, g, y


def main(runs):
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.neighbors import KNeighborsRegressor

    from sklearn.neighbors import NearestNeighbors

    cols = ["I", "V", "logit", "knn25", "knn100", "knn400", "hgb", "logit-rec", "logit+V", "cov", "I-cov", "I-unc"]
    print(f"{'run':40s} {'step':>6s} {'pairs':>6s} {'pos':>5s} {'truth':>5s} " + " ".join(f"{c:>9s}" for c in cols))
    agg = {c: [] for c in cols}
    for run in map(Path, runs):
        d = run / "diagnose"
        fit_rows, fit, truth_rows, s, g, y = run_pairs(d, ["env_step", "order", "s0", "s1", "g0", "g1", "label"])
        step = int(fit["env_step"][0])
        fs, fg, lab = np.c_[fit["s0"], fit["s1"]], np.c_[fit["g0"], fit["g1"]], fit["label"] > 0.5
        row = {"I": auc([float(r["i"]) for r in truth_rows], y)}
        has_v = all(r.get("v") not in (None, "") for r in truth_rows)
        row["V"] = auc([float(r["v"]) for r in truth_rows], y) if has_v else float("nan")

        def logit(weights=None):
            m = LogisticRegression(C=1.0, fit_intercept=False, max_iter=5000)
            m.fit(default_features(fs, fg), lab, sample_weight=weights)
            return m.predict_proba(default_features(s, g))[:, 1]

        row["logit"] = auc(logit(), y)
        n = len(lab)
        row["logit-rec"] = auc(logit(np.exp(-(n - 1 - fit["order"]) / (n / 3))), y)
        fit_v = np.array([float(r["v"]) if r.get("v") not in (None, "") else np.nan for r in fit_rows])
        if has_v and np.isfinite(fit_v).all():
            m = LogisticRegression(C=1.0, fit_intercept=False, max_iter=5000)
            m.fit(np.c_[default_features(fs, fg), fit_v / 10], lab)
            v = np.array([float(r["v"]) for r in truth_rows])
            row["logit+V"] = auc(m.predict_proba(np.c_[default_features(s, g), v / 10])[:, 1], y)
        else:
            row["logit+V"] = float("nan")
        for k in (25, 100, 400):
            m = KNeighborsRegressor(k).fit(np.c_[fs, fg], lab.astype(float))
            row[f"knn{k}"] = auc(m.predict(np.c_[s, g]), y)

        def geo_inputs(a, b):
            return np.c_[a, b, a - b, np.linalg.norm(a - b, axis=1)]

        m = HistGradientBoostingClassifier(max_iter=200, learning_rate=0.1, random_state=0)
        m.fit(geo_inputs(fs, fg), lab)
        row["hgb"] = auc(m.predict_proba(geo_inputs(s, g))[:, 1], y)
        near = NearestNeighbors(radius=0.5).fit(np.c_[fs, fg]).radius_neighbors(np.c_[s, g], return_distance=False)
        cov = np.array([len(k) >= 5 for k in near])
        i = np.array([float(r["i"]) for r in truth_rows])
        row["cov"], row["I-cov"], row["I-unc"] = cov.mean(), auc(i[cov], y[cov]), auc(i[~cov], y[~cov])
        for c in cols:
            agg[c].append(row[c])
        print(
            f"{str(run)[-40:]:40s} {step:6d} {n:6d} {lab.mean():5.2f} {y.mean():5.2f} "
            + " ".join(f"{row[c]:9.2f}" for c in cols)
        )
    print("mean +- std: " + " ".join(f"{c}: {np.nanmean(v):.2f} +- {np.nanstd(v):.2f}" for c, v in agg.items()))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1:])
