#!/usr/bin/env python3
"""Two configurations paired by seed, up to one env step, from their metrics.csv files (the per-
evaluation rows `rsa train` writes; docs/data/ keeps copies): manual resets by then, the final
distance at the last evaluation and its mean over all evaluations so far, and how many evaluations
succeeded at all. Prints one row per seed, then the paired counts ("fewer resets on k of n seeds")
and an exact two-sided sign test on the resets and on the mean final distance.

Usage:
  python3 scripts/paired_metrics.py --at 200000 \
      REF_NAME=docs/data/fig7-manipulate/rsa_seed_{seed}.csv \
      VARIANT_NAME=docs/data/fig7-manipulate/rsa-sf-gamma-0.99_seed_{seed}.csv [--seeds 0,1,2,3,4]

`{seed}` in a path is replaced by each seed; a seed is paired only where both files exist and
reach the step.
"""
import argparse
import csv
import sys
from pathlib import Path

from scipy.stats import binomtest  # installed with scikit-learn (make deps)


def rows_to(path, at):
    """The evaluation rows of `path` up to env step `at`, or None if the file stops short."""
    p = Path(path)
    if not p.exists():
        return None
    rows = [r for r in csv.DictReader(p.open()) if int(r["env_step"]) <= at]
    if not rows or int(rows[-1]["env_step"]) != at:
        return None
    return rows


def summary(rows):
    dist = [float(r["final_distance"]) for r in rows]
    return {
        "resets": int(float(rows[-1]["manual_resets"])),
        "aborts": int(float(rows[-1]["aborts"])) if "aborts" in rows[-1] else None,
        "final": dist[-1],
        "mean_dist": sum(dist) / len(dist),
        "evals": len(rows),
        "succeeded": sum(float(r["success_rate"]) > 0 for r in rows),
        "max_success": max(100 * float(r["success_rate"]) for r in rows),
    }


def sign_test(wins, losses):
    """Exact two-sided sign test, ties dropped (a binomial test of the wins at p = 1/2)."""
    n = wins + losses
    return binomtest(wins, n, 0.5).pvalue if n else 1.0


def named(arg):
    name, sep, pattern = arg.partition("=")
    if not sep or "{seed}" not in pattern:
        raise argparse.ArgumentTypeError(f"expected NAME=PATH_WITH_{{seed}}, got {arg!r}")
    return name, pattern


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--at", type=int, required=True, help="env step both runs must reach")
    ap.add_argument("--seeds", default="0,1,2,3,4", help="comma-separated seeds (default 0-4)")
    ap.add_argument("ref", type=named)
    ap.add_argument("variant", type=named)
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    (rn, rp), (vn, vp) = a.ref, a.variant
    print(f"up to env step {a.at}: {vn} against {rn}")
    print("| seed | resets (drops) | aborts | final distance, last eval | mean over evals | evals with success |")
    print("|---:|---|---|---|---|---|")
    pairs = []
    for seed in seeds:
        r, v = rows_to(rp.format(seed=seed), a.at), rows_to(vp.format(seed=seed), a.at)
        if r is None or v is None:
            missing = [n for n, x in ((rn, r), (vn, v)) if x is None]
            print(f"| {seed} | not paired: {', '.join(missing)} stops short of {a.at} or is missing |||||")
            continue
        r, v = summary(r), summary(v)
        pairs.append((seed, r, v))
        ab = f"{v['aborts']} / {r['aborts']}" if r["aborts"] is not None else "-"
        print(
            f"| {seed} | {v['resets']} / {r['resets']} | {ab} | {v['final']:.2f} / {r['final']:.2f} "
            f"| {v['mean_dist']:.2f} / {r['mean_dist']:.2f} | {v['succeeded']} / {r['succeeded']} of {v['evals']} |"
        )
    if not pairs:
        sys.exit("no seed reaches the step in both")
    n = len(pairs)
    fewer = sum(v["resets"] < r["resets"] for _, r, v in pairs)
    more = sum(v["resets"] > r["resets"] for _, r, v in pairs)
    closer = sum(v["mean_dist"] < r["mean_dist"] for _, r, v in pairs)
    farther = sum(v["mean_dist"] > r["mean_dist"] for _, r, v in pairs)
    ratio = [v["resets"] / r["resets"] for _, r, v in pairs if r["resets"] > 0]
    print(f"(cells: {vn} / {rn})")
    print(
        f"{vn}: fewer resets on {fewer} of {n} seeds, more on {more} (sign test p = {sign_test(fewer, more):.3f}); "
        f"resets ratio per seed {', '.join(f'{x:.2f}' for x in ratio)}"
    )
    print(
        f"{vn}: lower mean final distance on {closer} of {n} seeds, higher on {farther} "
        f"(sign test p = {sign_test(closer, farther):.3f})"
    )


if __name__ == "__main__":
    main()
