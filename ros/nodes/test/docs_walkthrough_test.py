#!/usr/bin/python3
"""Runs docs/ros.md's walk-through as it stands: the bash blocks between its
`<!-- walkthrough:begin -->` and `<!-- walkthrough:end -->` markers, in order, as one script with
`set -euo pipefail`, BUILD set to the build folder. Passes when the script succeeds and ends by
finding the replayed map equal to the live one. Whatever happens, every process the script
started (it runs in a session of its own) is stopped afterwards."""
import argparse
import os
import pathlib
import re
import signal
import subprocess
import sys


def walkthrough(markdown):
    section = re.search(r"<!-- walkthrough:begin -->(.*?)<!-- walkthrough:end -->", markdown, re.S)
    if not section:
        raise SystemExit("docs/ros.md: no <!-- walkthrough:begin --> … <!-- walkthrough:end --> section")
    blocks = re.findall(r"```bash\n(.*?)```", section.group(1), re.S)
    if not blocks:
        raise SystemExit("docs/ros.md: the walk-through has no ```bash blocks")
    return "set -euo pipefail\nset -x\n" + "\n".join(blocks)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--doc", required=True)
    parser.add_argument("--build", required=True)
    parser.add_argument("--timeout", type=float, default=300.0)
    args = parser.parse_args()
    script = walkthrough(pathlib.Path(args.doc).read_text())
    env = dict(os.environ, BUILD=args.build)
    process = subprocess.Popen(["bash", "-c", script], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, start_new_session=True)
    try:
        output, _ = process.communicate(timeout=args.timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        output, _ = process.communicate()
        print(output)
        print(f"FAILED: the walk-through did not finish within {args.timeout} s", file=sys.stderr)
        return 1
    finally:
        try:
            os.killpg(process.pid, signal.SIGINT)  # anything the script left running
        except ProcessLookupError:
            pass
    print(output)
    if process.returncode != 0:
        print(f"FAILED: the walk-through exited with status {process.returncode}", file=sys.stderr)
        return 1
    if "replayed map = live map" not in output:
        print("FAILED: the walk-through did not end with 'replayed map = live map'", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
