#!/usr/bin/python3
"""First frame of viewer pages in headless chromium (SwiftShader), loads interleaved page by page.

    scripts/viewer_first_frame.py A.html B.html [--loads 7]

Each load is a fresh `chromium --dump-dom` (as the viewer_browser test runs it) and, with a launcher
page that starts WebGL first, a load in a running browser. Prints each page's sorted first frames
(ms from navigation, as the page reports them) and the medians: the figures in docs/performance.md,
"Trial viewer". Interleaving keeps the machine's drift out of the ratio.
"""
import argparse
import html
import json
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile

CHROMIUM = ["chromium", "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--hide-scrollbars", "--window-size=1200,800", "--virtual-time-budget=10000"]
# A page that starts WebGL (chromium's GPU process, SwiftShader's set-up) and then opens the viewer:
# the viewer's first frame as in a browser already running. Also used by sim/test/viewer_browser_test.py.
LAUNCHER = """<!DOCTYPE html><html><body><canvas width="8" height="8"></canvas><script>
const gl = document.querySelector('canvas').getContext('webgl');
gl.clearColor(1, 1, 1, 1); gl.clear(gl.COLOR_BUFFER_BIT); gl.finish();
location.replace({url});
</script></body></html>
"""


def launcher_html(page):
    """The launcher page that opens `page` (a path) once WebGL is up."""
    return LAUNCHER.replace("{url}", json.dumps(page.resolve().as_uri()))


def first_frame(url):
    dom = subprocess.run(CHROMIUM + ["--dump-dom", url], capture_output=True, text=True, timeout=120).stdout
    match = re.search(r'<pre id="state">(.*?)</pre>', dom, re.S)
    if not match:
        raise SystemExit(f"{url}: the page reported no state")
    return json.loads(html.unescape(match.group(1)))["counts"]["first_frame_ms"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pages", nargs="+", type=pathlib.Path)
    parser.add_argument("--loads", type=int, default=7)
    args = parser.parse_args()
    times = {(page, mode): [] for page in args.pages for mode in ("fresh", "running")}
    with tempfile.TemporaryDirectory() as folder:
        launchers = {}
        for k, page in enumerate(args.pages):
            launchers[page] = pathlib.Path(folder) / f"launcher{k}.html"
            launchers[page].write_text(launcher_html(page))
        for _ in range(args.loads):
            for page in args.pages:
                times[page, "fresh"].append(first_frame(page.resolve().as_uri()))
                times[page, "running"].append(first_frame(launchers[page].resolve().as_uri()))
    for (page, mode), values in times.items():
        print(f"{page} ({page.stat().st_size / 1e6:.1f} MB), {mode} browser: median {statistics.median(values):.0f} ms "
              f"of {sorted(values)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
