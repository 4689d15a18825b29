#!/usr/bin/python3
"""A random planner in Python: at every step it picks one of the global planner's sampled
candidates uniformly at random (fruitcover executes the motion), until the plan-duration budget
is spent. Prints the coverage reached and writes it to OUT/random_planner.json."""
import argparse
import json
import pathlib

import numpy as np

import fruitcover


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="paper-1")
    parser.add_argument("--budget", type=float, default=120.0, help="plan duration (s)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--quick", action="store_true", help="a 20 s budget (what CI runs)")
    parser.add_argument("--out", default="out/examples/random_planner")
    args = parser.parse_args()
    budget = 20.0 if args.quick else args.budget
    rng = np.random.default_rng(args.seed)
    env = fruitcover.Environment(scenario=args.scenario, planner="global", budget=budget, seed=args.seed, images=False)
    _, info = env.reset()
    steps, truncated = 0, False
    while not truncated and steps < 200:
        candidates = info["candidates"]
        if not candidates:
            break
        _, reward, terminated, truncated, info = env.step(int(rng.integers(len(candidates))))
        steps += 1
        print(f"step {steps:3d}: {info['kind']:11s} reward {reward:+.4f}, plan duration {info['plan_duration']:6.1f} s")
        if terminated:  # every fruit detected: the episode is over
            break
    metrics = env.metrics()
    print(f"random planner: covered ROI volume {metrics['covered_roi_volume']:.3f}, "
          f"fruits {metrics['detected_fruits']} / {metrics['gt_fruits']} after {env.plan_duration:.1f} s")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "random_planner.json").write_text(json.dumps({"metrics": metrics, "steps": steps}, indent=2) + "\n")


if __name__ == "__main__":
    main()
