#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build (clang, ASan + UBSan) for a bounded time each, from
# the project's seed corpus and the committed regression inputs. Any crash, sanitizer report,
# leak, timeout or exception other than InputError is a finding: the run fails, and the input is
# in BUILD/fuzz-work/TARGET/ (crash-*, leak-*, timeout-*), to be committed under
# fuzz/regressions/TARGET/ once fixed.
# libFuzzer's random choices flow from --seed (default 1), so a run is a fixed sequence of inputs
# and a slower machine runs a prefix of it: what CI finds, the same command finds again here.
# --seed 0 draws a new seed per target (for hunting).
#   usage: scripts/fuzz.sh [--seconds N] [--seed S] [--build DIR] [TARGET...]   (FRUITCOVER_FUZZ_JOBS: targets at a time)
#   CI:    scripts/fuzz.sh --seconds 25            (10 targets, one per core: about 2 minutes on 2, seed 1)
#   long:  scripts/fuzz.sh --seconds 1800 --seed 0 (the run docs/reliability.md reports)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds=25
seed=1
build="$here/build-fuzz"
targets=()
while (($#)); do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if ((${#targets[@]} == 0)); then
  targets=(map_file texture mesh sdf_world model_config yaml_scene plant_params config experiment_spec views)
fi
work="$build/fuzz-work"
mkdir -p "$work"
"$build/fuzz/fuzz_corpus" "$work/seeds" > /dev/null
# stderr of the targets is kept per target; a clean exit of every target is the test.
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:${ASAN_OPTIONS:-}" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
export ASAN_OPTIONS UBSAN_OPTIONS
if [[ -f "$here/scripts/lsan.supp" ]]; then export LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp"; fi
# Targets run side by side, one per core (libFuzzer is single-threaded, so each gets the core it
# had when they ran one after another, and runs the same prefix of its fixed input sequence): on 2
# cores the 10 × 25 s of CI take 2 minutes instead of 4.
jobs="${FRUITCOVER_FUZZ_JOBS:-$(nproc 2>/dev/null || echo 2)}"

fuzz_one() {
  local target="$1" dir="$work/$1"
  mkdir -p "$dir/corpus"
  cp -n "$work/seeds/$target"/* "$dir/corpus/" 2>/dev/null || true
  local inputs=("$dir/corpus")
  [[ -d "$here/fuzz/regressions/$target" ]] && inputs+=("$here/fuzz/regressions/$target")
  if (cd "$dir" && "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -seed="$seed" -timeout=20 -rss_limit_mb=2560 -max_len=65536 \
        -print_final_stats=1 -artifact_prefix="$dir/" "${inputs[@]}" > "$dir/fuzz.log" 2>&1); then
    echo ok > "$dir/result"
  else
    echo finding > "$dir/result"
  fi
}

for target in "${targets[@]}"; do rm -f "$work/$target/result"; done
running=0
for target in "${targets[@]}"; do
  if ((running >= jobs)); then wait -n || true; running=$((running - 1)); fi
  fuzz_one "$target" &
  running=$((running + 1))
done
wait

status=0
printf '%-16s %12s %10s %s\n' target executions per_s result
for target in "${targets[@]}"; do
  dir="$work/$target"
  log="$dir/fuzz.log"
  if [[ "$(cat "$dir/result" 2>/dev/null)" == ok ]]; then
    result=ok
  else
    result="FINDING (see $log)"
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  printf '%-16s %12s %10s %s\n' "$target" "$runs" "$((runs / (seconds > 0 ? seconds : 1)))" "$result"
  if [[ "$result" != ok ]]; then
    # A CI log is often all there is of a finding: its report and the input itself go to stderr.
    {
      echo "---- $target: the end of $log"
      tail -n 40 "$log"
      for artifact in "$dir"/crash-* "$dir"/leak-* "$dir"/timeout-* "$dir"/oom-* "$dir"/slow-unit-*; do
        [[ -f "$artifact" ]] || continue
        echo "---- $target: $(basename "$artifact") ($(stat -c %s "$artifact") bytes), base64 of its first 4 KiB:"
        head -c 4096 "$artifact" | base64
      done
    } >&2
  fi
done
exit "$status"
