#!/usr/bin/env python3
"""Detected fruits and covered ROI volume per metre of row against plan duration (issue 18).

Reads the trials of one or more experiment folders (DIR/trials/<scene>/<planner>/seed-*/ with
summary.json and metrics.csv, as `fruitcover experiment` writes them) and prints a Markdown
table: for each scene and planner, the mean ± standard deviation over its trials of the detected
fruits per metre of row and of the covered ROI volume (the share of the whole row's fruit volume
seen, which a longer row needs proportionally more plan time for) at 25, 50, 75 and 100 % of the
plan-duration budget. The row's length is the plants' extent along x (budget / budget_per_metre).

    python3 scripts/row_coverage.py out/rows out/row-120 > docs/results/rows/coverage.md

Standard library only; exits 2 with a message naming the folder when nothing can be read.
"""
import csv
import json
import math
import pathlib
import statistics
import sys

FRACTIONS = (0.25, 0.5, 0.75, 1.0)


def value_at(rows, column, t):
    """The metric after the last motion that ended by plan duration t (0 before the first)."""
    value = 0.0
    for row in rows:
        if float(row["plan_duration_s"]) <= t + 1e-9:
            value = float(row[column])
    return value


def trial(folder):
    summary = json.loads((folder / "summary.json").read_text())
    with open(folder / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    per_metre = summary["config"]["trial"].get("budget_per_metre")
    if not per_metre:
        raise ValueError(f"{folder}: trial.budget_per_metre is not set: not a row trial")
    metres = summary["budget_s"] / per_metre
    budget = summary["budget_s"]
    fruits = {f: value_at(rows, "detected_fruits", f * budget) / metres for f in FRACTIONS}
    volume = {f: value_at(rows, "covered_roi_volume", f * budget) for f in FRACTIONS}
    return summary["scene"], summary["planner_name"], metres, budget, summary["gt_fruits"] / metres, fruits, volume


def cell(values):
    if len(values) == 1:
        return f"{values[0]:.2f}"
    return f"{statistics.mean(values):.2f} ± {statistics.stdev(values):.2f}"


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    groups = {}
    for name in argv[1:]:
        root = pathlib.Path(name) / "trials"
        folders = sorted(p.parent for p in root.glob("*/*/*/summary.json"))
        if not folders:
            print(f"row_coverage: {root}: no trials (expected <scene>/<planner>/<seed>/summary.json)", file=sys.stderr)
            return 2
        for folder in folders:
            try:
                scene, planner, metres, budget, truth, fruits, volume = trial(folder)
            except (OSError, KeyError, ValueError) as e:
                print(f"row_coverage: {folder}: {e}", file=sys.stderr)
                return 2
            g = groups.setdefault((metres, scene, planner), {"budget": budget, "truth": truth, "fruits": [], "volume": []})
            g["fruits"].append(fruits)
            g["volume"].append(volume)
    head = " | ".join(f"{int(100 * f)} %" for f in FRACTIONS)
    print(f"| scene | planner | n | row (m) | budget (s) | fruits per m | detected fruits per m at {head} | covered ROI volume at {head} |")
    print("|---|---|---:|---:|---:|---:|" + "---:|" * (2 * len(FRACTIONS)))
    for (metres, scene, planner), g in sorted(groups.items()):
        fruits = [cell([t[f] for t in g["fruits"]]) for f in FRACTIONS]
        volume = [cell([t[f] for t in g["volume"]]) for f in FRACTIONS]
        print(f"| {scene} | {planner} | {len(g['fruits'])} | {metres:.1f} | {g['budget']:.0f} | {g['truth']:.1f} | "
              + " | ".join(fruits) + " | " + " | ".join(volume) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
