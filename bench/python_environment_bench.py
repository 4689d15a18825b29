#!/usr/bin/python3
"""Environment steps per second from Python against the same steps in C++, in one run.

Runs build/bench/environment_bench (Google Benchmark: a reset and 8 global-planner steps on
paper-1, 3 × 3 iterations, median) and the same sequence through fruitcover.Environment
(images=False, candidates=False: what the C++ loop computes), then the per-call overhead of
rendering to NumPy against the render itself. Prints medians and ratios for docs/performance.md.

    PYTHONPATH=build/python python3 bench/python_environment_bench.py --build build
"""
import argparse
import json
import statistics
import subprocess
import time

import fruitcover

STEPS = 8


def python_steps(repetitions):
    env = fruitcover.Environment(scenario="paper-1", planner="global", budget=1e6, seed=1, images=False,
                                 candidates=False)
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        for _ in range(3):  # the C++ benchmark's 3 iterations
            env.reset()
            for _ in range(STEPS):
                env.step("planner")
        times.append((time.perf_counter() - start) / 3)
    return times


def cxx_steps(build):
    out = subprocess.run([f"{build}/bench/environment_bench", "--benchmark_format=json"], check=True,
                         capture_output=True, text=True).stdout
    for b in json.loads(out)["benchmarks"]:
        if b["name"].endswith("_median"):
            return b["real_time"] / 1000.0  # ms → s per iteration
    raise RuntimeError("no median in the benchmark output")


def render_overhead(repetitions):
    scene = fruitcover.Scene(scenario="paper-1")
    renderer = fruitcover.Renderer(scene)
    pose = fruitcover.look_at([0.0, -0.1, 0.8], [0.05, 0.56, 0.4])
    renderer.render_rgbd(pose)
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        renderer.render_rgbd(pose)
        times.append(time.perf_counter() - start)
    return times


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build")
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    cxx = cxx_steps(args.build)
    py = statistics.median(python_steps(args.repetitions))
    print(f"reset + {STEPS} global steps on paper-1: C++ {cxx:.3f} s, Python {py:.3f} s (medians); "
          f"{STEPS / cxx:.2f} vs {STEPS / py:.2f} steps/s; Python/C++ time {py / cxx:.3f}")
    render = statistics.median(render_overhead(20)) * 1000
    scene = fruitcover.Scene(scenario="paper-1")
    cxx_render = fruitcover.Renderer(scene)._time_render_ms(fruitcover.look_at([0.0, -0.1, 0.8], [0.05, 0.56, 0.4]), 20)
    print(f"render_rgbd to NumPy (640×480 RGB + depth + labels): {render:.2f} ms per call, the C++ render alone "
          f"{cxx_render:.2f} ms: overhead {render - cxx_render:.2f} ms (medians of 20)")


if __name__ == "__main__":
    main()
