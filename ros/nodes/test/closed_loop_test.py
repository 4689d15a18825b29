#!/usr/bin/python3
"""Closed-loop test of the ROS bridge over a real roscore (issue 15's acceptance test).

Starts a roscore on a free loopback port, the simulator node as the robot and the planner node,
runs a paper-1 trial of 30 s of plan duration over ROS, stops everything by pid, then
  * runs the same trial in-process (`fruitcover run`) and requires the ROS trial's coverage to
    reach at least 90 % of it (what differs, and why, is printed);
  * replays the bag the planner recorded with `fruitcover map --bag` and requires the same map
    as the live one, byte for byte;
  * prints the planner's latencies (observation in → motion out) for docs/performance.md.
Every process gets its own ROS_HOME and log folder in a temporary directory; nothing is left
running when the test ends, whatever the outcome.
"""
import argparse
import json
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client

TRIAL_CONFIG = """\
trial:
  planner: combined
  seed: 1
  budget: 30
"""
# Metrics the ROS trial must reach at 90 % of the in-process trial's.
COMPARED = ["covered_roi_volume", "mean_surface_coverage", "detected_rois", "detected_fruits"]


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Processes:
    """Started processes, stopped by pid with SIGINT (then SIGKILL) in reverse order."""

    def __init__(self, env, log_dir):
        self.env, self.log_dir, self.started = env, log_dir, []

    def start(self, name, argv):
        log = open(self.log_dir / f"{name}.log", "w")
        process = subprocess.Popen(argv, env=self.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        self.started.append((name, process, log))
        return process

    def stop_all(self):
        for name, process, log in reversed(self.started):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
                try:
                    process.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    os.killpg(process.pid, signal.SIGKILL)
                    process.wait()
            log.close()

    def dump_logs(self):
        for name, _, _ in self.started:
            text = (self.log_dir / f"{name}.log").read_text(errors="replace")
            print(f"----- {name} (last 40 lines) -----\n" + "\n".join(text.splitlines()[-40:]), file=sys.stderr)


def wait_for_master(uri, timeout_s):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            code, _, _ = xmlrpc.client.ServerProxy(uri).getSystemState("/closed_loop_test")
            if code == 1:
                return
        except OSError:
            pass
        time.sleep(0.2)
    raise RuntimeError(f"roscore at {uri} not ready within {timeout_s} s")


def run(argv, **kwargs):
    print("+", " ".join(str(a) for a in argv), flush=True)
    return subprocess.run(argv, check=True, **kwargs)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--planner", required=True, help="fruitcover_ros_planner executable")
    parser.add_argument("--sim", required=True, help="fruitcover_ros_sim executable")
    parser.add_argument("--cli", required=True, help="fruitcover executable")
    parser.add_argument("--keep", help="keep the outputs in this folder")
    parser.add_argument("--timeout", type=float, default=420.0, help="wall-time limit of the ROS trial (s)")
    args = parser.parse_args()

    tmp = pathlib.Path(args.keep) if args.keep else pathlib.Path(tempfile.mkdtemp(prefix="fruitcover-ros-"))
    tmp.mkdir(parents=True, exist_ok=True)
    port = free_port()
    env = dict(os.environ)
    env.update({
        "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1", "ROS_HOME": str(tmp / "ros_home"),
        "ROS_LOG_DIR": str(tmp / "ros_log"),
        # Debian's ROS tools run Debian's python3 (another one first on PATH lacks rospkg).
        "PATH": "/usr/bin:" + env.get("PATH", ""),
    })
    (tmp / "trial.yaml").write_text(TRIAL_CONFIG)
    for stale in ("resolved.yaml", "session.bag"):  # a kept folder's: the planner must wait for this run's
        (tmp / stale).unlink(missing_ok=True)
    processes = Processes(env, tmp)
    ok = False
    try:
        started = time.monotonic()
        processes.start("roscore", ["roscore", "-p", str(port)])
        wait_for_master(env["ROS_MASTER_URI"], 40.0)
        print(f"roscore ready on port {port} after {time.monotonic() - started:.1f} s", flush=True)
        # Bad input first: a missing configuration file is named, and the node exits non-zero.
        missing = tmp / "no_such_config.yaml"
        bad = subprocess.run([args.planner, f"_config:={missing}", "__name:=bad_planner"], env=env, capture_output=True,
                             text=True, timeout=60)
        if bad.returncode == 0 or str(missing) not in bad.stderr:
            raise RuntimeError(f"a missing config gave status {bad.returncode} and stderr {bad.stderr!r}")
        bad = subprocess.run([args.sim, "_clock:=sundial", "__name:=bad_sim"], env=env, capture_output=True, text=True,
                             timeout=60)
        if bad.returncode == 0 or "clock" not in bad.stderr:
            raise RuntimeError(f"a bad clock parameter gave status {bad.returncode} and stderr {bad.stderr!r}")
        # Misspelt and mistyped private parameters are refused at start with status 2, naming them.
        for argv, name in (([args.planner, "_dryrun:=true", "__name:=typo_planner"], "dryrun"),
                           ([args.planner, "_observation_timeout:=abc", "__name:=mistyped_planner"], "observation_timeout"),
                           ([args.sim, "_rgbd_rate:=fast", "__name:=mistyped_sim"], "rgbd_rate")):
            bad = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=60)
            if bad.returncode != 2 or name not in bad.stderr:
                raise RuntimeError(f"{argv[1]} gave status {bad.returncode} and stderr {bad.stderr!r}")
        print("bad input: named and refused by both nodes", flush=True)
        # The simulator first: it sets /use_sim_time and writes the resolved configuration the
        # planner plans with (the scene's sampling region included).
        processes.start("sim", [args.sim, f"_config:={tmp / 'trial.yaml'}", "_clock:=sim", "_real_time_factor:=1.0",
                                f"_write_config:={tmp / 'resolved.yaml'}"])
        deadline = time.monotonic() + 120.0
        while not (tmp / "resolved.yaml").exists():
            if time.monotonic() > deadline or processes.started[-1][1].poll() is not None:
                raise RuntimeError("the simulator node did not write its configuration")
            time.sleep(0.2)
        out = tmp / "ros"
        trial_start = time.monotonic()
        planner = processes.start("planner", [
            args.planner, f"_config:={tmp / 'resolved.yaml'}", "_structure_scenario:=paper-1", "_exit_when_finished:=true",
            f"_output_dir:={out}", f"_record_bag:={tmp / 'session.bag'}",
            # The documented string form of a list parameter (the budget the configuration has).
            "_overrides:=['trial.budget=30']"])
        try:
            status = planner.wait(timeout=args.timeout)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"the ROS trial did not finish within {args.timeout} s")
        ros_wall = time.monotonic() - trial_start
        if status != 0:
            raise RuntimeError(f"the planner node exited with status {status}")
        processes.stop_all()
        print(f"ROS trial: {ros_wall:.1f} s wall", flush=True)

        run([args.cli, "-q", "run", "--config", tmp / "trial.yaml", "--out", tmp / "inprocess"])
        inprocess = json.loads((tmp / "inprocess" / "summary.json").read_text())
        run([args.cli, "-q", "map", "--bag", tmp / "session.bag", "--scenario", "paper-1", "--out", tmp / "replay.ot",
             "--metrics", tmp / "replay_metrics.json", "--fruits", tmp / "replay_fruits.csv"], stdout=subprocess.DEVNULL)
        over_ros = json.loads((tmp / "replay_metrics.json").read_text())

        same_map = (tmp / "replay.ot").read_bytes() == (out / "map.ot").read_bytes()
        same_fruits = (tmp / "replay_fruits.csv").read_text().count("\n") == (out / "fruits.csv").read_text().count("\n")
        print(f"bag round trip: replayed map {'identical to' if same_map else 'DIFFERENT from'} the live map "
              f"({(out / 'map.ot').stat().st_size} bytes); fruit lists of equal length: {same_fruits}")
        latency = json.loads((out / "latency.json").read_text())
        print(f"latency observation → motion published: global step median {latency['global']['median_s']:.3f} s, "
              f"p95 {latency['global']['p95_s']:.3f} s ({latency['global']['n']} steps); 3DMTS median "
              f"{latency['m2s']['median_s']:.3f} s, p95 {latency['m2s']['p95_s']:.3f} s ({latency['m2s']['n']} steps)")
        print(f"plan duration over ROS {latency['plan_duration_s']:.1f} s, in-process {inprocess['plan_duration_s']:.1f} s;"
              f" motions over ROS {sum(1 for _ in open(out / 'steps.csv')) - 1} steps, in-process {inprocess['motions']} motions")
        failures = []
        if latency["plan_duration_s"] < 30.0:
            failures.append(f"plan duration over ROS {latency['plan_duration_s']:.1f} s < 30 s")
        for key in COMPARED:
            ratio = over_ros[key] / inprocess[key] if inprocess[key] else 1.0
            print(f"  {key:24s} ROS {over_ros[key]:.4f}  in-process {inprocess[key]:.4f}  ratio {ratio:.3f}")
            if ratio < 0.9:
                failures.append(f"{key}: {ratio:.3f} of the in-process trial (< 0.9)")
        if not same_map:
            failures.append("the map replayed from the bag differs from the live map")
        if failures:
            raise RuntimeError("; ".join(failures))
        ok = True
    except Exception as error:  # report, show the logs, clean up
        print(f"FAILED: {error}", file=sys.stderr)
        processes.stop_all()
        processes.dump_logs()
        if not args.keep:
            print(f"(outputs kept in {tmp})", file=sys.stderr)
            args.keep = str(tmp)
    finally:
        processes.stop_all()
        if ok and not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
