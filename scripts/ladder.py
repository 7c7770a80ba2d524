#!/usr/bin/env python3
"""The paper's system, rung by rung (issue 23): render-mode sweeps climbing one change at a
time from scenarios/paper1993.yaml to scenarios/render.yaml, and the table docs/ladder.md.
The oracles the runs are handed are added along the way and taken away again at the end:
scenarios/render.yaml is the honest host (DESIGN §10).

    python3 scripts/ladder.py --seeds 100 --out ladder/          # every rung, then the table
    python3 scripts/ladder.py --seeds 10 --out ladder/ --table docs/ladder.md
    python3 scripts/ladder.py --list                             # the rungs and their commands
    python3 scripts/ladder.py --seeds 100 --rungs 5-10 --out ladder/  # some rungs only
    python3 scripts/ladder.py --seeds 100 --rungs 0-4 --keep-others --out ladder/ \
        --table docs/ladder.md       # rerun some rungs, the other rows kept from the table

Each rung is one `trackgrasp sweep --scenario S --set ... --vary speed=0.1,0.2,0.3 --seeds N`
(seeds 1..N, worker processes, --threads T); a rung whose OUT/rungK/results.csv is complete is
not run again (delete it to rerun). The table: per speed, success, median |closure cross| of
the grasped runs, median time from the first measurement to closure; safety violations over the
rung; the oracles its runs list in summary.json. With --keep-others the rows of the rungs not
run are kept from the existing --table file (their cells as they were; the note under the
table says which rows were rerun, and when). TRACKGRASP names the binary (default: the build's
CLI). Exit 2 on bad arguments.
"""
import argparse
import csv
import json
import datetime
import os
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPEEDS = ["0.1", "0.2", "0.3"]
# The render mode's tuned PIPE program (scenarios/default.yaml's vision.pipe).
TUNED_PIPE = ("{profile: pipe1993, smooth: 5x5, border: replicate, temporal: I0-I2, "
              "gradient_shift: 2, lut_gain: 32, threshold: 8, it_floor: 3}")

# scenarios/render.yaml is the honest host; its runs without the host's own bias model and
# height correction, and with the two render oracles (scenarios/params/render_oracles.yaml).
NO_MODEL_SETS = ["sim.bias_model=false", "sim.bias_model_samples=4", "sim.altitude_sight_share=0"]
ORACLE_SETS = ["oracle.ego_render=true", "oracle.bias_synthesis=true"] + NO_MODEL_SETS

# (name, what changes, scenario, --set list): each rung's sets include the ones before it, back
# to the last rung that names a scenario.
RUNGS = [
    ("paper1993", "the 1993 system (scenarios/paper1993.yaml)", "scenarios/paper1993.yaml", []),
    ("tuned PIPE", "the render mode's PIPE program (5x5, I0-I2, K 32, T 8, floor 3)", None,
     ["vision.pipe=" + TUNED_PIPE]),
    ("ego mask", "the rendered ego-motion mask (oracle ego_render)", None,
     ["oracle.ego_render=true"]),
    ("best filter", "`best` (learns the path) and INTERCEPT after 2.5 m tracked", None,
     ["sim.filter=best", "control.grasp.min_track_m=2.5"]),
    ("closed loop", "the closed-loop intercept and the q6 room gate", None,
     ["control.grasp.closed_loop_intercept=true", "control.grasp.q6_room_gate=true"]),
    ("parked", "parked tracking: the arm waits beside the table, the host coasts near it, "
     "the rail-top altitude, 4 m tracked, 55 s", None,
     ["control.grasp.park_until_stable=true", "control.grasp.approach_s=1.0",
      "control.grasp.min_track_m=4.0", "sim.arm_coast_m=0.3", "sim.start_tool_W=[0.25,-0.45,0.3]",
      "sim.altitude=track", "duration=55"]),
    ("contact plan", "the contact on a straight, 0.5 s in, and the close gate", None,
     ["control.grasp.straight_curvature_1pm=3", "control.grasp.straight_entry_s=0.5",
      "control.grasp.close_jaw_tolerance_rad=0.07", "control.grasp.close_wait_s=0.5"]),
    ("oracles", "the bias map from a synthetic lap (oracle bias_synthesis): scenarios/render.yaml "
     "with the oracles' set (scenarios/params/render_oracles.yaml)", "scenarios/render.yaml",
     ORACLE_SETS),
    ("+ true rig", "the simulator's true cameras (oracle true_rig)", None,
     ["oracle.true_rig=true"]),
    ("no oracle", "no oracle at all: no ego mask, no bias map, its own rig",
     "scenarios/render.yaml", NO_MODEL_SETS),
    ("honest bias model", "no oracle, and the bias map from the host's own scene (a box of the "
     "train's size through its calibrated rig: sim.bias_model)", None, ["sim.bias_model=true"]),
    ("render.yaml", "the honest host, scenarios/render.yaml as committed (the honest_host set): "
     "the model's pixels point-sampled, half the height error taken off along the line of "
     "sight", "scenarios/render.yaml", []),
]


def rung_plan(k):
    """The scenario and the --set list of rung k (cumulative up to the last scenario change)."""
    scenario, sets = None, []
    for name, _, sc, s in RUNGS[: k + 1]:
        if sc is not None:
            scenario, sets = sc, []
        sets = sets + s
    return scenario, sets


def sweep_args(k, seeds, threads, out):
    scenario, sets = rung_plan(k)
    args = ["sweep", "--scenario", scenario]
    for s in sets:
        args += ["--set", s]
    return args + ["--vary", "speed=" + ",".join(SPEEDS), "--seeds", str(seeds), "--threads",
                   str(threads), "--out", out]


def shell_line(args):
    return "trackgrasp " + " ".join(a if all(c.isalnum() or c in "-_=./,:" for c in a)
                                    else "'" + a + "'" for a in args)


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def median(v):
    return statistics.median(v) if v else float("nan")


def oracles_of(cli, k):
    """The oracles rung k's runs are handed: summary.json of a 0.05 s run of its scenario."""
    scenario, sets = rung_plan(k)
    with tempfile.TemporaryDirectory(prefix="ladder.") as d:
        args = [cli, "sim", "--scenario", scenario, "--out", d]
        for s in sets + ["duration=0.05"]:
            args += ["--set", s]
        subprocess.run(args, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(d, "summary.json")) as f:
            return set(json.load(f).get("oracles", []))


def cell(rows):
    ok = [r for r in rows if r["success"] in ("1", "true")]
    crosses = [abs(float(r["closure_cross_mm"])) for r in ok]
    ttc = [float(r["time_to_closure_s"]) for r in ok if float(r["time_to_closure_s"]) >= 0]
    pct = 100.0 * len(ok) / len(rows) if rows else float("nan")
    text = f"{pct:.0f} %"
    if ok:
        text += f", {median(crosses):.1f} mm, {median(ttc):.1f} s"
    rms = [float(r["host_prediction_rms_mm"]) for r in rows if r["host_prediction_rms_mm"]]
    text += "; RMS > 10 m" if median(rms) > 1e4 else f"; RMS {median(rms):.0f} mm"
    failed = [r["failure_reason"] or r["error"] for r in rows if r not in ok]
    if failed:  # the commonest reason, its words up to the first figure
        words = max(set(failed), key=failed.count).split(" ")
        head = " ".join(w for w in words[:6] if not any(c.isdigit() for c in w))
        text += f" ({failed.count(max(set(failed), key=failed.count))}: {head})"
    return text


def parse_rungs(text):
    """'A-B' or 'A,B,...' (rung numbers) → a sorted list; None → every rung."""
    if text is None:
        return list(range(len(RUNGS)))
    ks = set()
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        ks.update(range(int(lo), int(hi or lo) + 1))
    if not ks or min(ks) < 0 or max(ks) >= len(RUNGS):
        raise ValueError(text)
    return sorted(ks)


def kept_cells(path):
    """Rung number -> its row's cells after the change column (10 / 20 / 30 cm/s, safety
    violations, oracles) in the table at path; {} when there is none."""
    cells = {}
    if not os.path.isfile(path):
        return cells
    with open(path) as f:
        for line in f:
            m = re.match(r"\| (\d+) ", line)
            parts = [c.strip() for c in line.strip().strip("|").split(" | ")]
            if m and len(parts) == 7:
                cells[int(m.group(1))] = parts[2:]
    return cells


def table(results, seeds, threads, machine, rungs_arg=None, kept=None):
    kept = {k: v for k, v in (kept or {}).items() if k not in results and k < len(RUNGS)}
    ks = sorted(set(results) | set(kept))
    only = " --rungs %s" % rungs_arg if rungs_arg else ""
    only += " --keep-others" if kept else ""
    lines = [
        "# The paper's system, rung by rung",
        "",
        "Generated by `python3 scripts/ladder.py --seeds %d --threads %d%s --out OUT --table "
        "docs/ladder.md` (do not edit by hand). Render mode, seeds 1–%d at each speed; each "
        "rung adds one change to the one above it (scenario and `--set`s below). A cell: "
        "success, median |closure cross| of the grasped runs, median time from the host's "
        "first measurement to closure; the median over the cell's runs of the host's prediction "
        "RMS against the truth (`host_prediction_rms_mm`: the whole run, TRACK included); in "
        "brackets the commonest failure and how many runs it took. Machine: %s." % (
            seeds, threads, only, seeds, machine),
        "",
        "| rung | change | 10 cm/s | 20 cm/s | 30 cm/s | safety violations | oracles |",
        "| --- | --- | --- | --- | --- | ---: | --- |",
    ]
    for k in ks:
        name, what = RUNGS[k][0], RUNGS[k][1]
        if k in kept:
            lines.append("| %d %s | %s | %s |" % (k, name, what, " | ".join(kept[k])))
            continue
        rows, oracles = results[k]
        by_speed = {s: [r for r in rows if abs(float(r["speed"]) - float(s)) < 1e-9] for s in SPEEDS}
        safety = sum(int(r["safety_violations"] or 0) for r in rows)
        lines.append("| %d %s | %s | %s | %s | %s | %d | %s |" % (
            k, name, what, *(cell(by_speed[s]) for s in SPEEDS), safety,
            ", ".join(sorted(oracles)) or "none"))
    if seeds < 100:
        lines += ["", "%d seeds per cell: a first reading; the full ladder is `--seeds 100` (%d "
                  "runs)." % (seeds, 100 * len(SPEEDS) * len(RUNGS))]
    if kept:
        lines += ["", "Rungs %s rerun on %s with this table's command; the rows of rungs %s "
                  "are kept from the table's earlier run (their configurations unchanged)." % (
                      ", ".join(str(k) for k in sorted(results)),
                      datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"),
                      ", ".join(str(k) for k in sorted(kept)))]
    if len(ks) < len(RUNGS):
        lines += ["", "Rungs %s only; the others are `--rungs` of their own (each rung's "
                  "command below holds the changes of the ones before it)." % rungs_arg]
    lines += ["", "Commands (`--seeds` and `--out` as above):", ""]
    for k in ks:
        lines.append("%d. `%s`" % (k, shell_line(sweep_args(k, seeds, threads, "OUT/rung%d" % k))))
    return "\n".join(lines) + "\n"


def write_atomically(path, text):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".ladder.")
    with os.fdopen(fd, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=100)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="ladder")
    ap.add_argument("--table", help="write the table here (default: OUT/ladder.md)")
    ap.add_argument("--list", action="store_true", help="print each rung's command and exit")
    ap.add_argument("--rungs", help="only these rungs: A-B or A,B,... (default: all)")
    ap.add_argument("--keep-others", action="store_true",
                    help="keep the other rungs' rows of the existing --table file")
    a = ap.parse_args()
    if a.seeds < 1 or a.threads < 1:
        print("ladder.py: --seeds and --threads: positive integers", file=sys.stderr)
        return 2
    try:
        ks = parse_rungs(a.rungs)
    except ValueError:
        print("ladder.py: --rungs: rung numbers 0..%d as A-B or A,B,..." % (len(RUNGS) - 1),
              file=sys.stderr)
        return 2
    if a.list:
        for k in ks:
            print(shell_line(sweep_args(k, a.seeds, a.threads, os.path.join(a.out, "rung%d" % k))))
        return 0
    cli = os.environ.get("TRACKGRASP", os.path.join(ROOT, "build/apps/trackgrasp/trackgrasp"))
    os.makedirs(a.out, exist_ok=True)
    results = {}
    for k in ks:
        out = os.path.join(a.out, "rung%d" % k)
        csv_path = os.path.join(out, "results.csv")
        if not (os.path.isfile(csv_path) and len(read_rows(csv_path)) == a.seeds * len(SPEEDS)):
            print("ladder: rung %d (%s)" % (k, RUNGS[k][0]), file=sys.stderr)
            subprocess.run([cli] + sweep_args(k, a.seeds, a.threads, out) + ["--quiet"],
                           cwd=ROOT, check=True)
        results[k] = (read_rows(csv_path), oracles_of(cli, k))
    machine = "%d cores, %s" % (os.cpu_count(), platform_cpu())
    path = a.table or os.path.join(a.out, "ladder.md")
    kept = kept_cells(path) if a.keep_others else None
    write_atomically(path, table(results, a.seeds, a.threads, machine, a.rungs, kept))
    return 0


def platform_cpu():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


if __name__ == "__main__":
    sys.exit(main())
