#!/usr/bin/python3
"""The trial viewer in a real browser (Debian's chromium, headless, WebGL through SwiftShader).

Runs a short paper-1 trial with `fruitcover run` (which writes viewer.html), loads the page at the
end of the trial and at motion 1 with `chromium --dump-dom`, and reads what the page reports
(window.fruitcoverViewer, mirrored into #state): the counts of fruits, detected fruits, instances,
viewpoints and voxels must be the trial's (summary.json, trajectory.csv), and the metrics at each
step metrics.csv's rows; the arm is drawn at every motion; the page logs no console message and
reports no error. The first frame's budget is judged in a running browser (a launcher page starts
WebGL first), median of three loads. Then a screenshot, kept as an artifact, must not be blank or one colour. Also
`fruitcover view` on the same folder must give the same page data, and `fruitcover view --map` on
the trial's map must load in the browser with the trial's voxels and fruits.
"""
import argparse
import base64
import csv
import html
import json
import pathlib
import re
import struct
import subprocess
import sys
import time

CHROMIUM = ["chromium", "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--hide-scrollbars", "--window-size=1200,800", "--virtual-time-budget=10000",
            "--enable-logging=stderr", "--v=0"]  # the page's console messages on stderr, as "CONSOLE" lines


# The viewer's first frame as in a browser already running, which is how a user opens it: a
# launcher page starts WebGL first (scripts/viewer_first_frame.py). A fresh `chromium --dump-dom`
# pays 0.5-1.3 s of GPU start inside the page's first WebGL call on this 2-core machine
# (docs/performance.md, "Trial viewer").
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "scripts"))
from viewer_first_frame import launcher_html  # noqa: E402


def warm_page_state(page):
    launcher = page.with_name(page.stem + "-warm-launcher.html")
    launcher.write_text(launcher_html(page))
    try:
        return page_state(page, url=launcher.resolve().as_uri())
    finally:
        launcher.unlink()


def page_state(page, step=None, url=None):
    url = url or page.resolve().as_uri() + (f"#step={step}" if step is not None else "")
    start = time.monotonic()
    result = subprocess.run(CHROMIUM + ["--dump-dom", url], capture_output=True, text=True, timeout=120)
    elapsed = time.monotonic() - start
    dom = result.stdout
    if 'data-ready="1"' not in dom:
        raise AssertionError(f"the page never set data-ready (chromium status {result.returncode}): "
                             f"{result.stderr[-2000:]}")
    match = re.search(r'<pre id="state">(.*?)</pre>', dom, re.S)
    if not match:
        raise AssertionError("the page reported no state")
    state = json.loads(html.unescape(match.group(1)))
    # Chromium prints every console message and uncaught exception as an INFO:CONSOLE line (without
    # its level); the page logs nothing of its own, so any such line is a failure.
    console = [line for line in result.stderr.splitlines() if ":CONSOLE" in line]
    if console or state.get("errors"):
        raise AssertionError(f"{url}: console messages {console[:5]}, page errors {state.get('errors')}")
    return state, elapsed


def voxel_keys(data, roi):
    """The page's plain or ROI voxels as sorted key triples (viewer.cpp's voxelData: base64 uint16)."""
    voxels = data["voxels"]
    raw = base64.b64decode(voxels["keys_b64"])
    keys = [tuple(struct.unpack_from("<3H", raw, 6 * i)) for i in range(voxels["count"])]
    return sorted(keys[voxels["plain_count"]:] if roi else keys[:voxels["plain_count"]])


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cli", required=True)
    parser.add_argument("--out", required=True, help="folder for the trial and the screenshot (kept)")
    parser.add_argument("--scenario", default="paper-1", help="built-in scene (paper-3: the 12-plant budget check)")
    parser.add_argument("--budget", default="20", help="plan-duration budget of the trial (s)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    trial = out / "trial"
    subprocess.run([args.cli, "-q", "run", "--scenario", args.scenario, "--planner", "combined", "--budget", args.budget, "--seed", "1",
                    "--out", str(trial)], check=True, stdout=subprocess.DEVNULL)
    page = trial / "viewer.html"
    summary = json.loads((trial / "summary.json").read_text())
    with open(trial / "metrics.csv") as f:
        rows = list(csv.DictReader(f))
    size_mb = page.stat().st_size / 1e6
    end, first_load = page_state(page)
    # The first-frame budget is judged on the median of three loads in a running browser (one load
    # on a shared 2-core machine varies by ±40 %); the fresh browser's load above is reported beside.
    warm = [warm_page_state(page) for _ in range(3)]
    if any(state["counts"] != end["counts"] | {"first_frame_ms": state["counts"].get("first_frame_ms")} for state, _ in warm):
        failures_warm = [state["counts"] for state, _ in warm]
        raise AssertionError(f"the page drew other counts when opened in a running browser: {failures_warm}, cold {end['counts']}")
    first_frames = sorted(state["counts"].get("first_frame_ms", 1e9) for state, _ in warm)
    first_frame = first_frames[1]
    counts = end["counts"]
    expected = {"fruits": summary["gt_fruits"], "detected_fruits": summary["detected_fruits"],
                "instances": summary["instances"], "viewpoints": summary["motions"] + 1}
    failures = [f"{key}: page {counts.get(key)}, trial {value}" for key, value in expected.items() if counts.get(key) != value]
    if counts.get("voxels", 0) <= counts.get("roi_voxels", 0) or counts.get("roi_voxels", 0) == 0:
        failures.append(f"voxels {counts.get('voxels')}, ROI voxels {counts.get('roi_voxels')}")
    last = rows[-1]
    if end["step"] != len(rows) - 1 or abs(end["metrics"]["covered_roi_volume"] - float(last["covered_roi_volume"])) > 1e-6:
        failures.append(f"at the end: step {end['step']} metrics {end['metrics'].get('covered_roi_volume')}, "
                        f"metrics.csv {last['covered_roi_volume']}")
    one, _ = page_state(page, step=1)
    if one["step"] != 1 or one["counts"]["viewpoints_shown"] != 2 or \
            abs(one["metrics"]["covered_roi_volume"] - float(rows[1]["covered_roi_volume"])) > 1e-6 or \
            one["metrics"]["detected_fruits"] != int(rows[1]["detected_fruits"]):
        failures.append(f"at motion 1: {one}, metrics.csv row 1 {rows[1]['covered_roi_volume']}")
    if counts.get("robot_links", 0) < 8 or counts.get("robot_structure", 0) != 1 or one["counts"].get("robot_links") != counts["robot_links"]:
        failures.append(f"the robot: {counts.get('robot_links')} links at the end, {one['counts'].get('robot_links')} at motion 1, "
                        f"{counts.get('robot_structure')} base structures (8 capsules and the pole or the gantry's travel)")
    if not 0 < one["counts"]["voxels_shown"] < end["counts"]["voxels_shown"] == counts["voxels"]:
        failures.append(f"the map does not grow with the slider: {one['counts']['voxels_shown']} voxels at motion 1, "
                        f"{end['counts']['voxels_shown']} at the end of {counts['voxels']}")
    # `fruitcover view` rebuilds the page from the folder's files: the same voxels, path and metrics
    # (fruit instances are refitted from the saved map, which keeps no per-frame segments).
    again = out / "view.html"
    subprocess.run([args.cli, "-q", "view", str(trial), "--out", str(again)], check=True, stdout=subprocess.DEVNULL)
    data = lambda p: json.loads(re.search(r"window\.FRUITCOVER_DATA = (.*?);</script>", p.read_text(), re.S).group(1))
    ours, theirs = data(again), data(page)
    # run's page orders each kind by the motion that first occupied it, view's by the map: same sets.
    for what, a, b in (("voxels", voxel_keys(ours, roi=False), voxel_keys(theirs, roi=False)),
                       ("ROI voxels", voxel_keys(ours, roi=True), voxel_keys(theirs, roi=True)),
                       ("metrics", ours["metrics"], theirs["metrics"]), ("path", ours["trajectory"], theirs["trajectory"])):
        if a != b:
            failures.append(f"fruitcover view wrote other {what} than run's viewer.html")
    if sorted(f["voxels"] for f in ours["instances"]) != sorted(f["voxels"] for f in theirs["instances"]):
        failures.append("fruitcover view found other fruit instances (voxel sets) than run's viewer.html")
    if ours["robot"]["links_by_row"] != theirs["robot"]["links_by_row"]:
        failures.append("fruitcover view drew the arm elsewhere than run's viewer.html")
    # A map alone (no trial): the map's voxels, the scene's fruits, no path and no robot.
    map_page = out / "map.html"
    subprocess.run([args.cli, "-q", "view", "--map", str(trial / "map.ot"), "--scenario", args.scenario, "--out", str(map_page)],
                   check=True, stdout=subprocess.DEVNULL)
    alone, _ = page_state(map_page)
    if alone["counts"]["voxels"] != counts["voxels"] or alone["counts"]["fruits"] != counts["fruits"] or \
            alone["counts"]["viewpoints"] != 0 or alone["counts"]["instances"] != counts["instances"]:
        failures.append(f"view --map: {alone['counts']}, the trial's page {counts}")
    screenshot = out / "viewer.png"
    subprocess.run(CHROMIUM + [f"--screenshot={screenshot}", page.resolve().as_uri()], capture_output=True, timeout=120)
    import matplotlib.image
    import numpy as np
    pixels = matplotlib.image.imread(str(screenshot))[:, :840, :3]  # the 3D view, left of the side panel
    colours = len(np.unique((pixels * 255).astype(np.uint8).reshape(-1, 3), axis=0))
    if pixels.std() < 0.02 or colours < 50:
        failures.append(f"the screenshot looks blank: std {pixels.std():.4f}, {colours} colours")
    if first_frame > 3000 or size_mb > 15:
        failures.append(f"budgets: first frame {first_frame} ms (≤ 3000; median of {first_frames} in a running browser), "
                        f"page {size_mb:.1f} MB (≤ 15)")
    print(f"viewer.html {size_mb:.1f} MB, first frame {first_frame} ms after navigation in a running browser "
          f"(median of {first_frames}), {counts.get('first_frame_ms')} ms in a fresh one, "
          f"{first_load:.1f} s with chromium's start; counts {counts}; "
          f"screenshot {screenshot} ({colours} colours)")
    if failures:
        print("FAILED: " + "; ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
