#!/usr/bin/env python3
"""Per-seed tables of the estimator study (docs/results.md, issue #14) from `rsa compare` directories
whose RSA runs were diagnosed (`rsa diagnose RUN --json > RUN/diagnose.stdout.json`).

usage: scripts/estimator_tables.py runs/est
"""
import csv, json, math, sys
from pathlib import Path


def final_row(run):
    rows = list(csv.DictReader(open(run / "metrics.csv")))
    return rows[-1]


def resets_by_cause(run):
    falls = rule = 0
    for line in open(run / "events.jsonl"):
        e = json.loads(line)
        if e.get("event") == "manual_reset":
            c = str(e.get("cause", ""))
            if "irreversible" in c:
                falls += 1
            else:
                rule += 1
    return falls, rule


def mean_std(v):
    m = sum(v) / len(v)
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
    return f"{m:.2f} ± {s:.2f}" if abs(m) < 10 else f"{m:.1f} ± {s:.1f}"


def main(root):
    root = Path(root)
    for study in sorted(p for p in root.iterdir() if p.is_dir()):
        print(f"\n### {study.name}\n")
        print("| algorithm | seed | final success | manual resets (pit falls / rule) | aborts |")
        print("|---|---:|---:|---:|---:|")
        agg = {}
        for alg in sorted(p for p in study.iterdir() if p.is_dir() and (p / "seed_0").exists()):
            for run in sorted(alg.glob("seed_*")):
                r = final_row(run)
                falls, rule = resets_by_cause(run)
                succ = float(r["success_rate"]) * 100
                print(f"| {alg.name} | {run.name[5:]} | {succ:.0f} % | {r['manual_resets']} ({falls} / {rule}) | {r['aborts']} |")
                a = agg.setdefault(alg.name, {"succ": [], "resets": [], "aborts": []})
                a["succ"].append(succ)
                a["resets"].append(int(r["manual_resets"]))
                a["aborts"].append(int(r["aborts"]))
        for name, a in agg.items():
            print(f"| **{name}** | mean ± std | {mean_std(a['succ'])} % | {mean_std(a['resets'])} | {mean_std(a['aborts'])} |")
        rsa = study / "rsa"
        diag = sorted(rsa.glob("seed_*/diagnose.stdout.json"))
        if not diag:
            continue
        print("\nDiagnosis of the RSA runs (`rsa diagnose`), per seed and checkpoint:\n")
        print("| seed | step | I AUC | I Brier | truth | psi AUC grid / reset buf / fwd buf | rule recall grid / reset / fwd | rule FPR grid / reset / fwd | lambda3 | inf. dist g1 / g2 / s0 (m) |")
        print("|---:|---:|---:|---:|---:|---|---|---|---:|---|")
        for f in diag:
            d = json.load(open(f))
            for c in d["checkpoints"]:
                a = c["reachability"]["all"]
                src = {s["source"]: s for s in c["psi"]["sources"]}
                order = ["grid", "reset_buffer", "forward_buffer"]
                fmt = lambda k: " / ".join(
                    "-" if src.get(o) is None or src[o].get(k) is None else f"{src[o][k]:.2f}" for o in order
                )
                rule = lambda k: " / ".join(
                    "-" if src.get(o) is None or not src[o].get("rule") or src[o]["rule"].get(k) is None
                    else f"{src[o]['rule'][k]:.2f}"
                    for o in order
                )
                inf = " / ".join(
                    "-" if i.get("mean_distance") is None else f"{i['mean_distance']:.2f}" for i in c["informative"]
                )
                lam = c["psi"].get("lambda3")
                lam = "-" if lam is None else f"{lam:.2f}"
                auc = "-" if a.get("auc") is None else f"{a['auc']:.2f}"
                print(f"| {f.parent.name[5:]} | {c['env_step']} | {auc} | {a['brier']:.2f} | {a['truth_success_rate']:.2f} | {fmt('auc')} | {rule('recall')} | {rule('false_positive_rate')} | {lam} | {inf} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/est")
