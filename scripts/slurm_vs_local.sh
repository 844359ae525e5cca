#!/bin/bash
# The same small sweep locally (--jobs 2) and through Slurm, ROUNDS times; prints the wall times
# and whether both summary.csv files are identical (docs/benchmarks.md, "rsa compare through Slurm").
#
# usage: SLURM_CONF=... scripts/slurm_vs_local.sh ROUNDS SEEDS STEPS [RSA]
#   e.g. scripts/slurm_vs_local.sh 3 '[0,1,2,3]' 3000      (8 cells of ~2 s)
#        scripts/slurm_vs_local.sh 3 '[0,1,2,3,4,5,6,7]' 1000   (16 cells of ~0.1 s)
# Needs a running cluster whose nodes see this directory, and python3, bc.
set -euo pipefail
rounds=$1 seeds=$2 steps=$3
rsa=${4:-$(dirname "$0")/../target/release/rsa}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(--config "$(dirname "$0")/../configs/compare/toy-room-trap.toml" --set 'compare.algorithms=["rsa","lnt"]'
      --set "compare.seeds=$seeds" --set "train.steps=$steps" --set "train.eval_every=$((steps / 2))")
now() { date +%s.%N; }
# Sum of the runs' own wall times (the last metrics row of each).
run_time() { tail -q -n1 "$1"/*/seed_*/metrics.csv | cut -d, -f2 | paste -sd+ | bc; }
gone() { [ -z "$(squeue -h -j "$1" 2>/dev/null)" ]; }
for round in $(seq "$rounds"); do
  rm -rf "$work/local" "$work/slurm"
  t0=$(now); "$rsa" compare "${args[@]}" --out "$work/local" --jobs 2 > /dev/null 2>&1; t1=$(now)
  load=$(cut -d' ' -f1 /proc/loadavg)
  t2=$(now); "$rsa" compare "${args[@]}" --out "$work/slurm" --backend slurm > /dev/null 2>&1
  read -r array agg < <(python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['submissions'][0]; print(s['array_job'], s['aggregate_job'])" "$work/slurm/sweep.json")
  until gone "$array"; do sleep 0.05; done; t3=$(now)
  until gone "$agg"; do sleep 0.05; done; t4=$(now)
  same=$(cmp -s "$work/local/summary.csv" "$work/slurm/summary.csv" && echo identical || echo DIFFERENT)
  printf 'round %d (load %s): local %.1f s (runs %.1f s) | slurm: cells %.1f s, with aggregation %.1f s (runs %.1f s) | summary.csv %s\n' \
    "$round" "$load" "$(echo "$t1 - $t0" | bc)" "$(run_time "$work/local")" \
    "$(echo "$t3 - $t2" | bc)" "$(echo "$t4 - $t2" | bc)" "$(run_time "$work/slurm")" "$same"
done
