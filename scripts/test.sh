#!/usr/bin/env bash
# README command 2: set up, build (warnings are errors), and run the whole test suite with ctest,
# then again under AddressSanitizer + UndefinedBehaviorSanitizer in a second build folder.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc 2>/dev/null || echo 2)"

if [[ ! -d "$here/../shared/gazebo" ]]; then
  echo "fruitcover test: shared test data missing at $here/../shared/gazebo; the tests that read it will fail" >&2
fi

"$here/scripts/setup.sh" "$here/build" -DFRUITCOVER_WERROR=ON
ctest --test-dir "$here/build" --output-on-failure --parallel "$jobs"

# A short experiment and its report, as a user runs them (issue 7): 2 trials x 2 planners on the
# generated paper-1 scenario, 20 s of plan duration each, two trials at a time.
ci_experiment="$here/build/ci-experiment"
rm -rf "$ci_experiment"
"$here/build/cli/fruitcover" experiment --scenarios paper-1 --planners combined,global --trials 2 --budget 20 \
  --jobs "$jobs" --out "$ci_experiment"
"$here/build/cli/fruitcover" report "$ci_experiment"
cat "$ci_experiment/report/table1.md"

# Sanitizers: tests only (no benchmarks), RelWithDebInfo for usable reports.
# -O1 -g1 keeps the instrumented build fast on 2 cores while giving file:line stack traces.
"$here/scripts/setup.sh" "$here/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DFRUITCOVER_WERROR=ON \
  -DFRUITCOVER_SANITIZE=ON -DFRUITCOVER_BUILD_BENCH=OFF
# LSAN_OPTIONS: third-party process-lifetime caches only (fontconfig, libltdl, loaded by PLplot's
# Cairo driver for the report's figures); see scripts/lsan.supp.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp" \
  ctest --test-dir "$here/build-asan" --output-on-failure --parallel "$jobs"
