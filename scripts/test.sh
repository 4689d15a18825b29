#!/usr/bin/env bash
# README command 2: set up, build (warnings are errors), and run the whole test suite with ctest,
# then the input readers under AddressSanitizer + UndefinedBehaviorSanitizer (clang) in a second
# build folder, and fuzz every parser for a bounded time.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc 2>/dev/null || echo 2)"

if [[ ! -d "$here/../shared/gazebo" ]]; then
  echo "fruitcover test: shared test data missing at $here/../shared/gazebo; the tests that read it will fail" >&2
fi

"$here/scripts/setup.sh" "$here/build" -DFRUITCOVER_WERROR=ON -DFRUITCOVER_ROS=ON -DFRUITCOVER_PYTHON=ON
ctest --test-dir "$here/build" --output-on-failure --parallel "$jobs"

# A short experiment and its report, as a user runs them (issue 7): 2 trials x 2 planners on the
# generated paper-1 scenario, 20 s of plan duration each, two trials at a time.
ci_experiment="$here/build/ci-experiment"
rm -rf "$ci_experiment"
"$here/build/cli/fruitcover" experiment --scenarios paper-1 --planners combined,global --trials 2 --budget 20 \
  --jobs "$jobs" --out "$ci_experiment"
"$here/build/cli/fruitcover" report "$ci_experiment"
cat "$ci_experiment/report/table1.md"

# Sanitizers and fuzzing: one clang build with ASan + UBSan whose libraries are also instrumented
# for libFuzzer. It builds what reads users' input (target fruitcover_sanitized: the fuzz targets,
# the CLI and its tests) and runs, under the sanitizers, the fuzz targets' replay of the seed
# corpus and the committed regression inputs, and the CLI's bad-input tests; then every libFuzzer
# target for a bounded time (scripts/fuzz.sh, about 5 minutes). The rest of the suite runs in the
# release build above only: under ASan on 2 cores it would double the CI time (docs/reliability.md).
# RelWithDebInfo with -O1 -g1 keeps the instrumented build fast while giving file:line traces.
FRUITCOVER_BUILD_TARGET=fruitcover_sanitized "$here/scripts/setup.sh" "$here/build-fuzz" \
  -DCMAKE_C_COMPILER=clang-19 -DCMAKE_CXX_COMPILER=clang++-19 \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DFRUITCOVER_WERROR=ON \
  -DFRUITCOVER_SANITIZE=ON -DFRUITCOVER_FUZZ=ON -DFRUITCOVER_BUILD_BENCH=OFF -DFRUITCOVER_CHECK_LAYERS=OFF -DFRUITCOVER_ROS=OFF -DFRUITCOVER_PYTHON=ON
# LSAN_OPTIONS: third-party process-lifetime caches only (fontconfig, libltdl, loaded by PLplot's
# Cairo driver for the report's figures); see scripts/lsan.supp.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp" \
  ctest --test-dir "$here/build-fuzz" --output-on-failure --parallel "$jobs" -R '^(fuzz_|BadInput[.])'
# The Python suite's map tests with the instrumented module: python3 is not instrumented, so the
# ASan runtime is preloaded; pymalloc off so that ASan sees every allocation; leaks off (the
# interpreter keeps its own until exit).
LD_PRELOAD="$(clang++-19 -print-file-name=libclang_rt.asan-x86_64.so)" PYTHONMALLOC=malloc \
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  PYTHONPATH="$here/build-fuzz/python" FRUITCOVER_EXE="$here/build-fuzz/cli/fruitcover" MPLBACKEND=Agg \
  /usr/bin/python3 -m pytest -q -p no:cacheprovider "$here/python/tests/test_core.py" -k map
"$here/scripts/fuzz.sh" --build "$here/build-fuzz" --seconds "${FRUITCOVER_FUZZ_SECONDS:-25}"
