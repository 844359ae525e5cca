#!/usr/bin/env python3
"""Per-seed tables of `rsa compare` directories for docs/results.md (issue #15): final and mean
success, manual resets split into irreversible states (trap falls, counted flips) and the
algorithm's own rule, aborts; 5-seed means with the sample std; and, paired by seed against a
reference algorithm, on how many seeds each method needed more resets.

A manual reset an algorithm's rule asked for while the agent sat in a pit counts as a trap fall
(the trainer logs it so since commit 65c7546; for older runs the pit test below reclassifies it).

usage: scripts/compare_tables.py [--ref rsa] DIR [DIR ...]
"""
import csv, json, math, sys
from pathlib import Path

# PointIMaze-Trap's pits: 0.6 m squares centred in the trap cells (rsa-envs-bullet defaults).
PITS = [(4.5, 0.5), (0.5, 2.5)]


def in_pit(state):
    return len(state) >= 2 and any(abs(state[0] - x) <= 0.3 and abs(state[1] - y) <= 0.3 for x, y in PITS)


def is_point_maze_trap(run):
    text = (run / "config.toml").read_text()
    return '"point-imaze-trap"' in text


def run_numbers(run):
    trap_task = is_point_maze_trap(run)
    rows = list(csv.DictReader(open(run / "metrics.csv")))
    irreversible = rule = aborts = 0
    for line in open(run / "events.jsonl"):
        try:
            e = json.loads(line)
        except json.JSONDecodeError:
            continue
        ev = e.get("event")
        if ev == "abort":
            aborts += 1
        elif ev == "manual_reset":
            cause = str(e.get("cause", ""))
            # "irreversible" or "irreversible:KIND" (flip, trap, ...): the supervisor's reset.
            if cause.split(":")[0] == "irreversible" or (trap_task and in_pit(e.get("state", []))):
                irreversible += 1
            else:
                rule += 1
    final = float(rows[-1]["success_rate"]) * 100
    mean = sum(float(r["success_rate"]) for r in rows) / len(rows) * 100
    return dict(final=final, mean=mean, irreversible=irreversible, rule=rule, resets=irreversible + rule,
                aborts=aborts)


def mean_std(v):
    m = sum(v) / len(v)
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
    return m, s


def fmt(v, digits=1):
    m, s = mean_std(v)
    return f"{m:.{digits}f} ± {s:.{digits}f}"


def table(d, ref):
    algos = {}
    for a in sorted(p for p in d.iterdir() if p.is_dir()):
        seeds = {}
        for s in sorted(a.glob("seed_*")):
            if (s / "metrics.csv").exists():
                seeds[int(s.name.split("_")[1])] = run_numbers(s)
        if seeds:
            algos[a.name] = seeds
    order = [x for x in ["rsa", "rsa-no-sie", "rsa-no-sf", "lnt", "lnt-mg", "r3l", "r3l-mg"] if x in algos]
    order += [x for x in algos if x not in order]
    print(f"\n### {d}\n")
    print("| algorithm | runs | final success % | mean success % | manual resets | irreversible (falls, flips) | own rule "
          "| aborts | per seed (final % / irreversible + rule) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for a in order:
        s = algos[a]
        per = ", ".join(f"{k}: {v['final']:.0f}/{v['irreversible']}+{v['rule']}" for k, v in sorted(s.items()))
        col = lambda key: [v[key] for v in s.values()]
        print(f"| {a} | {len(s)} | {fmt(col('final'))} | {fmt(col('mean'))} | {fmt(col('resets'))} | "
              f"{fmt(col('irreversible'))} | {fmt(col('rule'))} | {fmt(col('aborts'))} | {per} |")
    if ref in algos:
        print(f"\nPaired by seed against {ref} (seeds where the method needed more manual resets / more trap "
              f"resets / reached a higher final success than {ref}):\n")
        r = algos[ref]
        for a in order:
            if a == ref:
                continue
            common = sorted(set(r) & set(algos[a]))
            more = sum(algos[a][k]["resets"] > r[k]["resets"] for k in common)
            irreversible = sum(algos[a][k]["irreversible"] > r[k]["irreversible"] for k in common)
            succ = sum(algos[a][k]["final"] > r[k]["final"] for k in common)
            print(f"- {a}: more resets on {more}/{len(common)}, more irreversible resets on {irreversible}/{len(common)}, "
                  f"higher final success on {succ}/{len(common)}")


def main(argv):
    ref = "rsa"
    if len(argv) > 1 and argv[0] == "--ref":
        ref, argv = argv[1], argv[2:]
    if not argv:
        sys.exit(__doc__)
    for d in argv:
        table(Path(d), ref)


if __name__ == "__main__":
    main(sys.argv[1:])
