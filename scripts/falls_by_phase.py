#!/usr/bin/env python3
"""In which phase did each manual reset happen? Reads RUN/events.jsonl of RSA-style runs (phase
switches, aborts, manual resets) and prints, per run: manual resets while the forward policy
acted, while the reset policy acted, and how many of the reset-phase ones came within W steps
after an abort (the reset policy could not stop the momentum the forward policy left).

Options:
  --within W     the abort window (default 20)
  --cause C      count only manual resets whose cause starts with C (e.g. irreversible:trap)
  --steps A:B    count only manual resets at env steps A <= step < B (either end may be empty)
  --lookback L   attribute a reset to the phase that acted when the agent fell in (default 0: the
                 phase at the reset). The supervisor resets an agent that stays irreversible for
                 `patience` steps, or earlier when a phase ends there; with L = patience a
                 patience reset goes to the phase acting L - 1 steps before it (exact where the
                 agent cannot leave the trap), a reset at a phase end to the phase that ended
                 (the fall came at most L steps before; `at a phase end` counts those).

Usage: python3 scripts/falls_by_phase.py [--within W] [--cause C] [--lookback L] [--steps A:B] RUN_DIR [RUN_DIR ...]
"""
import json
import sys
from pathlib import Path


def phase_at(switches, step):
    """The phase acting at `step`: the target of the last switch before it (runs begin in reset)."""
    phase = "reset"
    for s, to in switches:
        if s >= step:
            break
        phase = to
    return phase


def falls(run, within, cause, lookback, lo, hi):
    events = [json.loads(line) for line in (Path(run) / "events.jsonl").open()]
    switches = [(e["step"], e["to"]) for e in events if e["event"] == "phase_switch"]
    switch_steps = {s for s, _ in switches}
    aborts = [e["step"] for e in events if e["event"] == "abort"]
    fwd = rst = after_abort = at_phase_end = 0
    for e in events:
        if e["event"] != "manual_reset" or not e.get("cause", "").startswith(cause):
            continue
        step = e["step"]
        if not lo <= step < hi:
            continue
        if step in switch_steps:
            at_phase_end += 1
        if not lookback:
            # the supervisor resets after the step that fell in; a phase that ended at that step
            # has already switched
            phase = phase_at(switches, step + 1)
        elif step in switch_steps:
            # a phase ended in the trap (an abort, a horizon): the phase that ended
            phase = phase_at(switches, step)
        else:
            # `patience` steps in the trap: the phase acting at the first of them
            phase = phase_at(switches, step - lookback + 1)
        if phase == "forward":
            fwd += 1
        else:
            rst += 1
            last = max((a for a in aborts if a <= step), default=None)
            if last is not None and step - last <= within + lookback:
                after_abort += 1
    return fwd, rst, after_abort, at_phase_end


def main(args):
    within, cause, lookback, lo, hi = 20, "", 0, 0, float("inf")
    while args[:1] and args[0].startswith("--"):
        if args[0] in ("--help", "-h"):
            print(__doc__)
            sys.exit(0)
        if len(args) < 2:
            sys.exit(f"{args[0]} needs a value; usage: see --help")
        opt, val, args = args[0], args[1], args[2:]
        if opt == "--within":
            within = int(val)
        elif opt == "--cause":
            cause = val
        elif opt == "--lookback":
            lookback = int(val)
        elif opt == "--steps":
            a, _, b = val.partition(":")
            lo, hi = int(a or 0), float(b) if b else float("inf")
        else:
            sys.exit(f"unknown option {opt}; allowed: --within, --cause, --lookback, --steps")
    if not args:
        print(__doc__)
        sys.exit(2)
    print(f"{'run':56s} {'forward':>8s} {'reset':>6s} {'reset <= ' + str(within) + ' after abort':>24s}"
          f" {'at a phase end':>15s}")
    for run in args:
        f, r, a, p = falls(run, within, cause, lookback, lo, hi)
        print(f"{run:56s} {f:8d} {r:6d} {a:24d} {p:15d}")


if __name__ == "__main__":
    main(sys.argv[1:])
