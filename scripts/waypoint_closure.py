#!/usr/bin/env python3
"""Would composing I through waypoints rank reachability better? An offline check on a run's last
checkpoint (the files `rsa diagnose` writes): refit I's default logistic model on the pairs the
run's I was fitted to (RUN/diagnose/estimator_pairs.csv; `refit_estimator.py`'s `logit`, which
reproduces I), then score the truth pairs (RUN/diagnose/reachability_pairs.csv) with

    I_k(s, g) = max(I(s, g), max_w I(s, w)^a * I(w, g)^a)   over waypoints w,

the waypoints being K goals the run fitted I on (its own achieved states, no map knowledge; the
closure of Search on the Replay Buffer, one hop). `a` >= 1 charges a hop for the forward policy
having to chain two rollouts it never practised together. Printed: AUC of I (the run's), of the
refit, and of I_k per `a`; the same on the truth pairs near the fitted pairs and on the others
(`refit_estimator.py`'s `cov` split).

Point-maze runs only (m(s) = state[0:2], 2-D goals).

Usage: python3 scripts/waypoint_closure.py [--waypoints K] RUN_DIR [RUN_DIR ...]   (K default 200)
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reachability_references import auc  # noqa: E402
from refit_estimator import default_features, run_pairs  # noqa: E402

POWERS = (1.0, 1.5, 2.0)


def main(args):
    from sklearn.linear_model import LogisticRegression
    from sklearn.neighbors import NearestNeighbors

    k = 200
    if args[:1] == ["--waypoints"]:
        k, args = int(args[1]), args[2:]
    if not args:
        print(__doc__)
        sys.exit(2)
    cols = ["I", "refit"] + [f"hop^{a:g}" for a in POWERS]
    print(f"{'run':36s} " + " ".join(f"{c:>8s}" for c in cols) + "   (covered / others)")
    agg = {c: [] for c in cols}
    for run in map(Path, args):
        d = run / "diagnose"
        _, fit, truth, s, g, y = run_pairs(d, ["env_step", "s0", "s1", "g0", "g1", "label"])
        fs, fg, lab = np.c_[fit["s0"], fit["s1"]], np.c_[fit["g0"], fit["g1"]], fit["label"] > 0.5
        m = LogisticRegression(C=1.0, fit_intercept=False, max_iter=5000).fit(default_features(fs, fg), lab)

        def model(a, b):
            return m.predict_proba(default_features(a, b))[:, 1]

        rng = np.random.default_rng(0)
        w = fg[rng.choice(len(fg), size=min(k, len(fg)), replace=False)]
        n, nw = len(s), len(w)
        i_sw = model(np.repeat(s, nw, axis=0), np.tile(w, (n, 1))).reshape(n, nw)
        i_wg = model(np.repeat(w, n, axis=0), np.tile(g, (nw, 1))).reshape(nw, n).T
        direct = model(s, g)
        scores = {"I": np.array([float(r["i"]) for r in truth]), "refit": direct}
        for a in POWERS:
            scores[f"hop^{a:g}"] = np.maximum(direct, ((i_sw * i_wg) ** a).max(axis=1))
        near = NearestNeighbors(radius=0.5).fit(np.c_[fs, fg]).radius_neighbors(np.c_[s, g], return_distance=False)
        cov = np.array([len(x) >= 5 for x in near])
        row = {c: auc(v, y) for c, v in scores.items()}
        split = " ".join(f"{auc(v[cov], y[cov]):.2f}/{auc(v[~cov], y[~cov]):.2f}" for v in scores.values())
        for c in cols:
            agg[c].append(row[c])
        print(f"{str(run)[-36:]:36s} " + " ".join(f"{row[c]:8.2f}" for c in cols) + "   " + split)
    print("mean: " + " ".join(f"{c} {np.mean(v):.3f}" for c, v in agg.items()))


if __name__ == "__main__":
    main(sys.argv[1:])
