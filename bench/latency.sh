#!/usr/bin/env bash
# Glass-to-display latency percentiles of mimic, as a user runs it (not run by CI).
#
#   bench/latency.sh [--frames N] [--person m.model] [--video v]
#
# Runs the built `mimic` on recordings/franck.webm (its first N frames, default 750 = 30 s):
#   1. paced replay, headless, trace only (analysis, manifold and avatar motion, nothing drawn);
#   2. paced replay, headless, the composed view written to a video (avatar rendered offscreen);
#   3. paced replay in a window (under xvfb-run when there is no display);
#   4. live through the fake V4L2 camera (tests/fake_v4l2, LD_PRELOAD) playing the same
#      recording at 25 fps, headless with a trace;
#   5. the same live run in a window.
# and prints each run's "latency p50, p90, p99, max" line (capture to display: a camera's driver
# timestamp, or the moment a paced file's frame was due, to the frame shown; see app/pipeline.h).
# Without --person it calibrates a person model from the first 1000 frames once
# (build/bench-tmp/franck1000.model).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${MIMIC_BUILD_DIR:-build}
MIMIC=$BUILD/src/app/mimic
FAKE=$BUILD/tests/libfake_v4l2.so
FRAMES=750
VIDEO=recordings/franck.webm
PERSON=
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) FRAMES=$2; shift 2 ;;
    --person) PERSON=$2; shift 2 ;;
    --video) VIDEO=$2; shift 2 ;;
    *) echo "bench/latency.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
for f in "$MIMIC" "$FAKE" "$VIDEO"; do
  [ -e "$f" ] || { echo "bench/latency.sh: $f is missing (build first: scripts/build)" >&2; exit 1; }
done
TMP=$BUILD/bench-tmp
mkdir -p "$TMP"
if [ -z "$PERSON" ]; then
  PERSON=$TMP/franck1000.model
  if [ ! -f "$PERSON" ]; then
    echo "calibrating $PERSON from the first 1000 frames of $VIDEO ..."
    "$MIMIC" calibrate "$VIDEO" --max-frames 1000 --out "$PERSON" >/dev/null 2>&1
  fi
fi
window() {
  if [ -z "${DISPLAY:-}" ]; then xvfb-run -a -s "-screen 0 1920x1080x24" "$@"; else "$@"; fi
}
report() {  # name, log
  local line
  line=$(grep -E "^(replay|live): latency p50" "$2" | sed -E 's/^(replay|live): //') || true
  printf '%-44s %s\n' "$1" "${line:-FAILED (see $2)}"
}
common=(--person "$PERSON" --max-frames "$FRAMES" --trace "$TMP/latency.jsonl")

"$MIMIC" replay "$VIDEO" "${common[@]}" --headless --pace realtime >"$TMP/r1.log" 2>&1 || true
report "paced replay, headless, trace only" "$TMP/r1.log"
"$MIMIC" replay "$VIDEO" "${common[@]}" --headless --pace realtime --out "$TMP/latency.mp4" \
  >"$TMP/r2.log" 2>&1 || true
report "paced replay, headless, video with avatar" "$TMP/r2.log"
window "$MIMIC" replay "$VIDEO" "${common[@]}" --pace realtime >"$TMP/r3.log" 2>&1 || true
report "paced replay, window" "$TMP/r3.log"

fake=(env LD_PRELOAD="$FAKE" MIMIC_FAKE_V4L2_VIDEO="$VIDEO" MIMIC_FAKE_V4L2_FPS=25
      MIMIC_FAKE_V4L2_MAX_FRAMES="$FRAMES")
"${fake[@]}" "$MIMIC" live --device /dev/video-mimic-fake "${common[@]}" --headless \
  >"$TMP/r4.log" 2>&1 || true
report "fake camera live, headless, trace only" "$TMP/r4.log"
window "${fake[@]}" "$MIMIC" live --device /dev/video-mimic-fake "${common[@]}" \
  >"$TMP/r5.log" 2>&1 || true
report "fake camera live, window" "$TMP/r5.log"
