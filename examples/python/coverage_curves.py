#!/usr/bin/python3
"""A short experiment from Python: coverage against plan duration for the built-in combined and
global planners and a random Python policy, a few seeds each, plotted with matplotlib as mean ± std
(OUT/coverage_curves.png) and written as CSV (OUT/coverage_curves.csv)."""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fruitcover  # noqa: E402


def episode(policy, scenario, budget, seed):
    planner = "global" if policy == "random" else policy
    env = fruitcover.Environment(scenario=scenario, planner=planner, budget=budget, seed=seed, images=False,
                                 candidates=policy == "random")
    _, info = env.reset()
    rng = np.random.default_rng(seed)
    times, coverage = [0.0], [env.metrics()["covered_roi_volume"]]
    terminated, truncated, idle = False, False, 0
    # Until the budget is spent, every fruit is detected (the episode is over then), or nothing moves.
    while not (terminated or truncated) and idle < 10:
        if policy == "random":
            if not info["candidates"]:
                break
            action = int(rng.integers(len(info["candidates"])))
        else:
            action = "planner"
        _, _, terminated, truncated, info = env.step(action)
        idle = 0 if info["moved"] else idle + 1
        if info["moved"]:
            times.append(info["plan_duration"])
            coverage.append(info["metrics"]["covered_roi_volume"])
    return np.array(times), np.array(coverage)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="paper-1")
    parser.add_argument("--budget", type=float, default=120.0)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="20 s, 2 seeds (what CI runs)")
    parser.add_argument("--out", default="out/examples/coverage_curves")
    args = parser.parse_args()
    budget, seeds = (20.0, 2) if args.quick else (args.budget, args.seeds)
    grid = np.linspace(0.0, budget, 41)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = ["policy,seed,plan_duration_s,covered_roi_volume"]
    figure, axes = plt.subplots(figsize=(6, 4))
    for policy in ("combined", "global", "random"):
        curves = []
        for seed in range(1, seeds + 1):
            times, coverage = episode(policy, args.scenario, budget, seed)
            rows += [f"{policy},{seed},{t:.4f},{c:.6f}" for t, c in zip(times, coverage)]
            # Coverage holds between motions: a step function on the grid.
            curves.append(coverage[np.searchsorted(times, grid, side="right") - 1])
        curves = np.array(curves)
        mean, std = curves.mean(axis=0), curves.std(axis=0)
        axes.plot(grid, mean, label=policy)
        axes.fill_between(grid, mean - std, mean + std, alpha=0.2)
        print(f"{policy:8s}: covered ROI volume {mean[-1]:.3f} ± {std[-1]:.3f} after {budget:.0f} s ({seeds} seeds)")
    axes.set_xlabel("plan duration (s)")
    axes.set_ylabel("covered ROI volume")
    axes.set_title(f"{args.scenario}: coverage against plan duration")
    axes.legend()
    figure.tight_layout()
    figure.savefig(out / "coverage_curves.png", dpi=120)
    (out / "coverage_curves.csv").write_text("\n".join(rows) + "\n")
    print(f"wrote {out / 'coverage_curves.png'}")


if __name__ == "__main__":
    main()
