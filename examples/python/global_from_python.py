#!/usr/bin/python3
"""The paper's global planner with its choice made in Python: from the candidates fruitcover
samples and scores (utility = gain − α·distance), take the ROI list's best when its utility beats
the threshold, else the exploration list's best; on a refused motion try the next one. Compared
with the built-in `global` planner on the same scene and seed."""
import argparse
import json
import pathlib

import fruitcover

ROI_THRESHOLD = 0.0  # the default global_planner.roi_utility_threshold (see fruitcover.default_config())


def choose(candidates):
    roi = [i for i, c in enumerate(candidates) if c["kind"] == "roi"]
    exploration = [i for i, c in enumerate(candidates) if c["kind"] == "exploration"]
    if roi and candidates[roi[0]]["utility"] > ROI_THRESHOLD:
        return [i for i in roi if candidates[i]["utility"] > 0.0]
    return [i for i in exploration if candidates[i]["utility"] > 0.0]


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="paper-1")
    parser.add_argument("--budget", type=float, default=120.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--quick", action="store_true", help="a 20 s budget (what CI runs)")
    parser.add_argument("--out", default="out/examples/global_from_python")
    args = parser.parse_args()
    budget = 20.0 if args.quick else args.budget
    env = fruitcover.Environment(scenario=args.scenario, planner="global", budget=budget, seed=args.seed, images=False)
    _, info = env.reset()
    over, idle = False, 0
    while not over and idle < 5:
        moved = False
        # A refused motion leaves the state, and so the candidate list, as it was: try the next.
        for index in choose(info["candidates"]):
            _, _, terminated, truncated, step_info = env.step(index)
            over = terminated or truncated
            if step_info["moved"] or over:
                moved, info = True, step_info
                break
        idle = 0 if moved else idle + 1
    ours = env.metrics()
    builtin = fruitcover.run_trial(scenario=args.scenario, planner="global", budget=budget, seed=args.seed)
    print(f"Python-chosen global: covered ROI volume {ours['covered_roi_volume']:.3f}, fruits {ours['detected_fruits']}")
    print(f"built-in global:      covered ROI volume {builtin['covered_roi_volume']:.3f}, fruits {builtin['detected_fruits']}")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "global_from_python.json").write_text(json.dumps({"python": ours, "builtin": {
        k: builtin[k] for k in ("covered_roi_volume", "detected_fruits", "detected_rois", "plan_duration_s")}}, indent=2))


if __name__ == "__main__":
    main()
