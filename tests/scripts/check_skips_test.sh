#!/usr/bin/env bash
# scripts/check-skips on hand-written ctest logs: an allowed skip passes, any other skipped or
# disabled test fails naming it, a log without skips passes.
set -uo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cat >"$tmp/clean.log" <<'LOG'
100% tests passed, 0 tests failed out of 3

Total Test time (real) =   1.00 sec
LOG
cat >"$tmp/allowed.log" <<'LOG'
 9/12 Test  #9: AvatarPreview.ContactSheet .......***Skipped   0.05 sec
100% tests passed, 0 tests failed out of 12

Total Test time (real) =   1.00 sec

The following tests did not run:
	  9 - AvatarPreview.ContactSheet (Skipped)
LOG
cat >"$tmp/gl.log" <<'LOG'
100% tests passed, 0 tests failed out of 12

The following tests did not run:
	  9 - AvatarPreview.ContactSheet (Skipped)
	 10 - DefaultHeadRender.NeutralFrontMatchesGolden (Skipped)
	 11 - GlTest.FacecapAndRobotRender (Disabled)
LOG

scripts/check-skips "$tmp/clean.log" >"$tmp/out" 2>&1 || fail "clean log: $(cat "$tmp/out")"
[ ! -s "$tmp/out" ] || fail "clean log printed: $(cat "$tmp/out")"
scripts/check-skips "$tmp/allowed.log" >"$tmp/out" 2>&1 || fail "allowed skip failed: $(cat "$tmp/out")"
if scripts/check-skips "$tmp/clean.log" "$tmp/gl.log" >"$tmp/out" 2>&1; then
  fail "unexpected skips passed"
fi
grep -q "DefaultHeadRender.NeutralFrontMatchesGolden was skipped" "$tmp/out" || fail "$(cat "$tmp/out")"
grep -q "GlTest.FacecapAndRobotRender was skipped" "$tmp/out" || fail "$(cat "$tmp/out")"
if grep -q "AvatarPreview.ContactSheet" "$tmp/out"; then fail "allowed skip reported: $(cat "$tmp/out")"; fi
echo "check-skips: 3 cases passed"
