#!/usr/bin/env bash
# Wall time of `mimic calibrate` on a whole recording, as a user runs it (not run by CI):
#
#   bench/calibrate.sh [--video v] [--runs N]
#
# Runs the built mimic on recordings/franck.webm (default) with --tracking-threads 1 (serial
# tracking, the default) and 0 (one segment per core), N times each
# (default 1), and prints each run's wall time and its "tracking s, model s" line.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${MIMIC_BUILD_DIR:-build}
MIMIC=$BUILD/src/app/mimic
VIDEO=recordings/franck.webm
RUNS=1
while [ $# -gt 0 ]; do
  case "$1" in
    --video) VIDEO=$2; shift 2 ;;
    --runs) RUNS=$2; shift 2 ;;
    *) echo "bench/calibrate.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x "$MIMIC" ] || { echo "bench/calibrate.sh: $MIMIC not built (cmake --build $BUILD --target mimic)" >&2; exit 1; }
[ -f "$VIDEO" ] || { echo "bench/calibrate.sh: $VIDEO: no such file" >&2; exit 1; }
OUT=$BUILD/bench-tmp
mkdir -p "$OUT"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores"
for threads in 1 0; do
  for run in $(seq "$RUNS"); do
    start=$(date +%s.%N)
    "$MIMIC" calibrate "$VIDEO" --tracking-threads "$threads" --out "$OUT/calibrate.model" \
      2>"$OUT/calibrate.log"
    end=$(date +%s.%N)
    label=$([ "$threads" = 1 ] && echo "serial tracking" || echo "tracking per core")
    printf '%s, run %d: %.1f s wall; %s\n' "$label" "$run" "$(echo "$end - $start" | bc)" \
      "$(grep -o 'tracking [0-9.]* s, model [0-9.]* s' "$OUT/calibrate.log")"
  done
done
