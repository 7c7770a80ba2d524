#!/usr/bin/env python3
"""The table of scripts/first_sight_eval.sh: one row per layout and speed from OUT/*/results.csv.

    python3 scripts/first_sight_table.py OUT [LAYOUT ...]

LAYOUT: the row order (OUT/LAYOUT/results.csv; the eval script passes its own list); none: every
folder of OUT with a results.csv, by name.

Columns: runs, success, median time from the host's first measurement to closure (all runs that
closed), closures before the first lap after the first measurement ends (the lap's length over
the speed; an open path's length: before its end), median |closure cross| (runs that closed),
safety violations. Lap lengths come from the scenario files (scenarios/L.yaml).
"""
import csv
import math
import statistics
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
NAMES = {"default": "stadium", "random": "random (seed 1)", "random_1_20": "random, seeds 1-20",
         "conveyor": "conveyor (open)"}


def lap_length_m(layout):
    scenario = {"random_1_20": "random", "reversal": "reversal"}.get(layout, layout)
    track = yaml.safe_load((ROOT / "scenarios" / f"{scenario}.yaml").read_text())
    track = (track.get("world") or {}).get("track") or {}
    kind = track.get("kind", "stadium")
    if kind == "segments":
        return sum(s["length_m"] for s in track["segments"])
    if kind == "random":
        return track["random"]["length_m"]
    return 2 * track.get("straight_m", 0.3) + 2 * math.pi * track.get("radius_m", 0.15)


def number(row, key):
    try:
        x = float(row[key])
    except (KeyError, ValueError):
        return None
    return x if math.isfinite(x) else None


def cell(rows, lap_m, speed):
    closed = [r for r in rows if r["closed"] == "1"]
    ttc = [number(r, "time_to_closure_s") for r in closed]
    ttc = [t for t in ttc if t is not None and t >= 0]
    cross = [abs(number(r, "closure_cross_mm")) for r in closed if number(r, "closure_cross_mm") is not None]
    ok = sum(r["success"] == "1" for r in rows)
    first_lap = "—" if speed is None else f"{100 * sum(t < lap_m / speed for t in ttc) / len(rows):.0f} %"
    median = lambda xs, f: f.format(statistics.median(xs)) if xs else "—"
    return (f"{len(rows)} | {100 * ok / len(rows):.0f} % | {median(ttc, '{:.2f} s')} | {first_lap} | "
            f"{median(cross, '{:.1f} mm')} | {sum(int(r['safety_violations'] or 0) for r in rows)}")


def main(out, layouts):
    print("| layout | speed | runs | success | median time to closure | closed in the first lap "
          "| median \\|closure cross\\| | safety violations |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for layout in layouts or sorted(p.parent.name for p in Path(out).glob("*/results.csv")):
        path = Path(out) / layout / "results.csv"
        if not path.exists():
            continue
        rows = list(csv.DictReader(path.open()))
        lap_m = lap_length_m(layout)
        speeds = sorted({r["speed"] for r in rows}) if "speed" in rows[0] else [None]
        for sp in speeds:
            sel = [r for r in rows if sp is None or r["speed"] == sp]
            label = "profile" if sp is None else f"{100 * float(sp):.0f} cm/s"
            print(f"| {NAMES.get(layout, layout)} | {label} | {cell(sel, lap_m, None if sp is None else float(sp))} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "first_sight", sys.argv[2:])
