#!/bin/bash
# loop steps/s of RSA on hand-reach under update schedules, 3 interleaved rounds
# Usage: scripts/bench_update_schedules.sh  (RSA=path/to/rsa OUT=file.jsonl to override); one JSON line per call
cd "$(dirname "$0")/.."
out=${OUT:-runs/utd_bench.jsonl}; mkdir -p "$(dirname "$out")"; : > $out
for round in 1 2 3; do
 for v in "utd1" "utd0.5" "utd0.25" "net128"; do
  case $v in
   utd1) set="";;
   utd0.5) set="--set algorithm.forward.updates_per_step=0.5 --set algorithm.reset.updates_per_step=0.5";;
   utd0.25) set="--set algorithm.forward.updates_per_step=0.25 --set algorithm.reset.updates_per_step=0.25";;
   net128) set="--set forward_policy.actor.hidden=[128,128] --set forward_policy.critic.hidden=[128,128] --set reset_policy.actor.hidden=[128,128] --set reset_policy.critic.hidden=[128,128]";;
  esac
  r=$(${RSA:-./target/release/rsa} bench curriculum --config configs/hand-reach.toml $set --loop-steps 4000 --repeats 5 --json 2>&1)
  echo "{\"variant\": \"$v\", \"round\": $round, \"result\": $r}" >> $out
 done
done
