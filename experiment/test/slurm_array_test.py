#!/usr/bin/python3
"""`fruitcover experiment --slurm` on a real single-node Slurm (scripts/slurm-local.sh).

Runs a 2 planners × 2 trials × 20 s experiment on paper-1 locally, then the same experiment as a
4-task job array; cancels one array task while it runs; checks that the array's other tasks
completed, that the cancelled shard's trial is not in the folder as complete, that rerunning the
same `--slurm --wait` command submits only that shard and completes it, and at the end that every
trial is there exactly once with metrics.csv byte-identical to the local run's, and that `report`
merges the folder. The daemons are always stopped, also on failure or on a timeout's SIGTERM.
"""
import argparse
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

EXPERIMENT = ["--scenarios", "paper-1", "--planners", "combined,global", "--trials", "2", "--budget", "20", "--seed", "1"]


def task_states(job):
    out = subprocess.run(["scontrol", "show", "job", "-o", job], capture_output=True, text=True).stdout
    states = {}
    for line in out.splitlines():
        task = re.search(r"ArrayTaskId=(\S+)", line)
        state = re.search(r"JobState=(\S+)", line)
        if task and state and task.group(1).isdigit():
            states[int(task.group(1))] = state.group(1)
    return states


def wait_until(what, predicate, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.2)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def trial_dirs(root):
    return sorted(p.relative_to(root) for p in (root / "trials").glob("*/*/*") if p.is_dir())


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cli", required=True)
    parser.add_argument("--slurm-local", required=True, help="scripts/slurm-local.sh")
    parser.add_argument("--out", required=True, help="folder for the two experiments (kept)")
    args = parser.parse_args()
    out = pathlib.Path(args.out).resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    local, array = out / "local", out / "array"
    cluster = pathlib.Path(tempfile.mkdtemp(prefix="fruitcover-slurm-"))
    # ctest's timeout sends SIGTERM: turn it into an exception so the daemons are stopped.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("SIGTERM"))
    failures = []
    job, states, cluster_up = "?", {}, float("nan")
    start = time.monotonic()
    try:
        up = subprocess.run([args.slurm_local, "up", str(cluster)], capture_output=True, text=True)
        if up.returncode != 0:
            raise AssertionError(f"slurm-local.sh up failed: {up.stderr}")
        os.environ["SLURM_CONF"] = str(cluster / "slurm.conf")
        cluster_up = time.monotonic() - start
        subprocess.run([args.cli, "-q", "experiment", *EXPERIMENT, "--out", str(local), "--jobs", "2"],
                       check=True, stdout=subprocess.DEVNULL)
        # The array, without --wait: cancel task 1 while it runs a trial.
        submitted = subprocess.run([args.cli, "-q", "experiment", *EXPERIMENT, "--out", str(array), "--slurm"],
                                   check=True, capture_output=True, text=True)
        job = submitted.stdout.strip()
        if not job.isdigit():
            raise AssertionError(f"--slurm printed '{job}', not a job id")
        wait_until("task 1 to run", lambda: task_states(job).get(1) == "RUNNING", 60)
        time.sleep(2.0)  # into its trial (preflight and start-up take ~1 s; a trial ≥ 5 s)
        subprocess.run(["scancel", f"{job}_1"], check=True)
        states = wait_until("the array to end",
                            lambda: (lambda s: s if len(s) == 4 and all(v not in ("PENDING", "RUNNING", "COMPLETING")
                                                                         for v in s.values()) else None)(task_states(job)), 120)
        if states != {0: "COMPLETED", 1: "CANCELLED", 2: "COMPLETED", 3: "COMPLETED"}:
            failures.append(f"after cancelling task 1: {states}")
        complete = [d for d in trial_dirs(array) if (array / d / "summary.json").exists() and not d.name.endswith(".partial")]
        if len(complete) != 3:
            failures.append(f"{len(complete)} complete trials after the cancelled array (expected 3): {complete}")
        # Resubmission: the same command; only shard 2/4 has work left.
        again = subprocess.run([args.cli, "-q", "experiment", *EXPERIMENT, "--out", str(array), "--slurm", "--wait"],
                               capture_output=True, text=True)
        script = (array / "slurm" / "array.sbatch").read_text()
        if again.returncode != 0 or "#SBATCH --array=1\n" not in script or "\t2/4\tCOMPLETED\t0\t0" not in again.stdout:
            failures.append(f"resubmission: rc {again.returncode}, stdout {again.stdout!r}, stderr {again.stderr[-1500:]!r}, "
                            f"array line {re.search(r'--array=.*', script).group(0)}")
        nothing = subprocess.run([args.cli, "-q", "experiment", *EXPERIMENT, "--out", str(array), "--slurm"],
                                 capture_output=True, text=True)
        if nothing.returncode != 0 or "nothing to submit" not in nothing.stdout:
            failures.append(f"a third submission should find nothing to do: {nothing.stdout!r} {nothing.stderr[-500:]!r}")
        # Every trial exactly once, each as the local run made it.
        if trial_dirs(array) != trial_dirs(local) or len(trial_dirs(local)) != 4:
            failures.append(f"trial folders: array {trial_dirs(array)}, local {trial_dirs(local)}")
        for d in trial_dirs(local):
            a, b = array / d / "metrics.csv", local / d / "metrics.csv"
            if not a.exists() or a.read_bytes() != b.read_bytes():
                failures.append(f"{d}/metrics.csv differs between the array and the local run")
        report = subprocess.run([args.cli, "-q", "report", str(array)], capture_output=True, text=True)
        if report.returncode != 0 or not (array / "report" / "results.json").exists():
            failures.append(f"report: {report.stderr[-500:]}")
        logs = sorted((array / "slurm" / "logs").glob("*.out"))
        if len(logs) != 5:
            failures.append(f"{len(logs)} task logs (4 tasks + 1 resubmitted): {logs}")
    finally:
        down = subprocess.run([args.slurm_local, "down", str(cluster)], capture_output=True, text=True)
        if down.returncode != 0:
            failures.append(f"slurm-local.sh down: {down.stderr}")
        leftovers = subprocess.run(["pgrep", "-f", f"(slurmctld|slurmd|munged).*{cluster}"], capture_output=True, text=True).stdout
        if leftovers.strip():
            failures.append(f"daemons still running after down: {leftovers.split()}")
    print(f"slurm: cluster up in {cluster_up:.1f} s, whole test {time.monotonic() - start:.1f} s; job {job}; "
          f"tasks after the cancel {dict(sorted(states.items()))}")
    shutil.rmtree(cluster, ignore_errors=True)
    if failures:
        print("FAILED: " + "; ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
