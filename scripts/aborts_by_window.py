#!/usr/bin/env python3
"""Do psi's aborts go on as long as the agent meets traps? Per run and window of env steps, from
RUN/events.jsonl: the aborts, those whose state lay within 0.5 m of a pit's opening, and the pit
falls (manual resets with cause "irreversible"). Point-maze runs (the pits are read from the run's
config.toml, or the default map of its task).

Usage: python3 scripts/aborts_by_window.py RUN_DIR [RUN_DIR ...]   (RUN_DIR = .../rsa/seed_N)
"""
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reachability_references import run_map  # noqa: E402

WINDOWS = [0, 2500, 5000, 10000, 15000, 20001]
NEAR = 0.5


def pits_of(rows, cell):
    """Centres of the pit cells ('t') of a map, in metres (row 0 of the map at the top)."""
    interior = [r[1:-1] for r in rows[1:-1]]
    n = len(interior)
    return [((cx + 0.5) * cell, (n - 1 - ry + 0.5) * cell) for ry, r in enumerate(interior) for cx, c in enumerate(r) if c == "t"]


def main(runs):
    labels = [f"{a / 1000:g}-{min(b, 20000) / 1000:g}k" for a, b in zip(WINDOWS, WINDOWS[1:])]
    print("windows: " + ", ".join(labels))
    total = np.zeros((3, len(labels)), int)
    for run in map(Path, runs):
        rows, cell, pit = run_map(run)
        pits = pits_of(rows, cell)

        def edge(x, y):
            return min(np.hypot(max(abs(x - mx) - pit / 2, 0), max(abs(y - my) - pit / 2, 0)) for mx, my in pits)

        counts = np.zeros((3, len(labels)), int)  # aborts, aborts near a pit, pit falls
        for line in (run / "events.jsonl").open():
            e = json.loads(line)
            k = int(np.searchsorted(WINDOWS, e.get("step", 0), side="right")) - 1
            if not 0 <= k < len(labels):
                continue
            if e["event"] == "abort":
                counts[0, k] += 1
                state = e.get("state") or []
                counts[1, k] += bool(pits) and len(state) >= 2 and edge(*state[:2]) <= NEAR
            elif e["event"] == "manual_reset" and e.get("cause") == "irreversible":
                counts[2, k] += 1
        total += counts
        print(f"{run}: aborts {counts[0].tolist()} (near a pit {counts[1].tolist()}), pit falls {counts[2].tolist()}")
    print(f"all: aborts {total[0].tolist()} (near a pit {total[1].tolist()}), pit falls {total[2].tolist()}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1:])
