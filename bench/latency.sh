#!/usr/bin/env bash
# Glass-to-display latency percentiles of mimic, as a user runs it (not run by CI).
#
#   bench/latency.sh [--frames N] [--person m.model] [--video v] [--mimic path/to/mimic]
#
# Runs the built `mimic` on recordings/franck.webm (its first N frames, default 750 = 30 s):
#   1. paced replay, headless, trace only (analysis, manifold and avatar motion, nothing drawn);
#   2. paced replay, headless, the composed view written to a video (avatar rendered offscreen);
#   3. paced replay in a window (under xvfb-run when there is no display);
#   4. live through the fake V4L2 camera (tests/fake_v4l2, LD_PRELOAD) playing the same
#      recording at 25 fps, headless with a trace;
#   5. the same live run in a window.
# and prints each run's "latency p50, p90, p99, max" line (capture to display: a camera's driver
# timestamp, or the moment a paced file's frame was due, to the frame shown; see app/pipeline.h),
# the rate of frames shown, how many were skipped at the display, and PASS/FAIL against the
# case's budget on the latency p50 (the budgets are in budget() below):
#   - headless, trace only (replay and live): one frame period (40 ms at 25 fps);
#   - a window (replay and live): one frame period plus one draw (the run's display p50), the
#     latency of a player that shows the newest frame (issue #26); live in a window also against
#     the rate goal of 25 fps;
#   - headless video: no budget (every frame is written; when drawing is slower than the frame
#     period the queues fill and the latency grows, by design).
# Without --person it calibrates a person model from the first 1000 frames once
# (build/bench-tmp/franck1000.model).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${MIMIC_BUILD_DIR:-build}
MIMIC=$BUILD/src/app/mimic
FAKE=$BUILD/tests/libfake_v4l2.so
FRAMES=750
VIDEO=recordings/franck.webm
PERIOD_MS=40  # franck.webm and the fake camera: 25 fps
RATE_GOAL=25  # fps shown, live in a window
PERSON=
MIMIC_BIN=
while [ $# -gt 0 ]; do
  case "$1" in
    --mimic) MIMIC_BIN=$2; shift 2 ;;  # another build of mimic (a before/after comparison)
    --frames) FRAMES=$2; shift 2 ;;
    --person) PERSON=$2; shift 2 ;;
    --video) VIDEO=$2; shift 2 ;;
    *) echo "bench/latency.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$MIMIC_BIN" ] && MIMIC=$MIMIC_BIN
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
field() {  # log, sed expression on the summary lines: prints the first match
  sed -nE "$2" "$1" | head -1
}
report() {  # name, log, budget kind (frame | frame+draw | none), rate goal (optional)
  local log=$2 p50 draw fps shown verdict budget
  p50=$(field "$log" 's/^(replay|live): latency p50 ([0-9.]+),.*/\2/p')
  draw=$(field "$log" 's/^(replay|live): latency .*display p50 ([0-9.]+) ms.*/\2/p')
  fps=$(field "$log" 's/^(replay|live): [0-9]+ frames processed.*\(([0-9.]+) fps\).*/\2/p')
  shown=$(field "$log" 's/^(replay|live): [0-9]+ captured, [0-9]+ not analysed; ([0-9]+ frames analysed: .*skipped).*/\2/p')
  if [ -z "$p50" ]; then printf '%-44s FAILED to run (see %s)\n' "$1" "$log"; return; fi
  case "$3" in
    frame) budget=$PERIOD_MS ;;
    frame+draw) budget=$(awk -v a="$PERIOD_MS" -v b="${draw:-0}" 'BEGIN { print a + b }') ;;
    *) budget= ;;
  esac
  if [ -z "$budget" ]; then verdict="no budget"
  elif awk -v x="$p50" -v b="$budget" 'BEGIN { exit !(x <= b) }'; then verdict="PASS p50 <= $budget ms"
  else verdict="FAIL p50 > $budget ms"; fi
  if [ -n "${4:-}" ]; then
    if awk -v x="${fps:-0}" -v g="$4" 'BEGIN { exit !(x >= g) }'; then verdict="$verdict; PASS >= $4 fps"
    else verdict="$verdict; FAIL < $4 fps"; fi
  fi
  printf '%-44s %s\n%-44s %s fps%s; %s\n' "$1" "$(field "$log" 's/^(replay|live): (latency p50.*)/\2/p')" \
    "" "${fps:-?}" "${shown:+ ($shown)}" "$verdict"
}
common=(--person "$PERSON" --max-frames "$FRAMES" --trace "$TMP/latency.jsonl")

"$MIMIC" replay "$VIDEO" "${common[@]}" --headless --pace realtime >"$TMP/r1.log" 2>&1 || true
report "paced replay, headless, trace only" "$TMP/r1.log" frame
"$MIMIC" replay "$VIDEO" "${common[@]}" --headless --pace realtime --out "$TMP/latency.mp4" \
  >"$TMP/r2.log" 2>&1 || true
report "paced replay, headless, video with avatar" "$TMP/r2.log" none
window "$MIMIC" replay "$VIDEO" "${common[@]}" --pace realtime >"$TMP/r3.log" 2>&1 || true
report "paced replay, window" "$TMP/r3.log" frame+draw

fake=(env LD_PRELOAD="$FAKE" MIMIC_FAKE_V4L2_VIDEO="$VIDEO" MIMIC_FAKE_V4L2_FPS=25
      MIMIC_FAKE_V4L2_MAX_FRAMES="$FRAMES")
"${fake[@]}" "$MIMIC" live --device /dev/video-mimic-fake "${common[@]}" --headless \
  >"$TMP/r4.log" 2>&1 || true
report "fake camera live, headless, trace only" "$TMP/r4.log" frame
window "${fake[@]}" "$MIMIC" live --device /dev/video-mimic-fake "${common[@]}" \
  >"$TMP/r5.log" 2>&1 || true
report "fake camera live, window" "$TMP/r5.log" frame+draw "$RATE_GOAL"
