#!/usr/bin/env bash
# Tests scripts/deploy/nightly.sh on four simulated nights in a temp directory (quick criterion
# runs, a 2000-job version of sweeps/nightly.toml): night 1 sets the baseline and passes;
# night 2 passes with results equal to night 1; night 3 runs a changed model (a wider sensor
# window) and must fail on the result change; night 4 runs with a threshold no figure can
# meet and must fail on regressions. Prints one closing line; exit 0 when all four behaved.
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed 's/^samples = .*/samples = 2000/' sweeps/nightly.toml >"$work/nightly.toml"
sed 's/^\[gearbox\]/[gearbox]\nstage1.window_factor = 1.05/' "$work/nightly.toml" >"$work/changed.toml"
export NIGHTLY_DIR=$work/nights NIGHTLY_QUICK=1
fail() {
    echo "nightly-selftest: FAIL ($*)"
    exit 1
}
night() { # DATE SPEC THRESHOLD: runs one night, prints its closing line, returns its exit code
    local code=0
    NIGHTLY_DATE=$1 NIGHTLY_SPEC=$2 NIGHTLY_THRESHOLD=$3 bash scripts/deploy/nightly.sh >"$work/$1.log" 2>&1 || code=$?
    tail -n 1 "$work/$1.log"
    return "$code"
}
night 2026-01-01 "$work/nightly.toml" 10 || fail "night 1 exited $?"
night 2026-01-02 "$work/nightly.toml" 10 || fail "night 2 exited $?"
grep -q "AGREE" "$NIGHTLY_DIR/2026-01-02/report.md" || fail "night 2 report does not say AGREE"
code=0
night 2026-01-03 "$work/changed.toml" 10 || code=$?
((code == 1)) || fail "night 3 (changed results) exited $code, want 1"
grep -q "results changed" "$work/2026-01-03.log" || fail "night 3 does not report the result change"
code=0
night 2026-01-04 "$work/changed.toml" -1 || code=$?
((code == 1)) || fail "night 4 (impossible threshold) exited $code, want 1"
grep -q "regression" "$work/2026-01-04.log" || fail "night 4 does not report regressions"
grep -q "results changed" "$work/2026-01-04.log" && fail "night 4 repeats night 3's results: no change expected"
rows=$(wc -l <"$NIGHTLY_DIR/history.jsonl")
((rows == 4)) || fail "history has $rows rows, want 4"
python3 -c "
import json, sys
rows = [json.loads(l) for l in open('$NIGHTLY_DIR/history.jsonl')]
assert [r['result_change'] for r in rows] == [False, False, True, False], rows
assert all(r['jobs_per_s'] > 0 and r['newmark_step_us'] > 0 for r in rows)
assert not rows[1]['regressions'] and rows[3]['regressions']
" || fail "history rows are wrong"
echo "nightly-selftest: PASS (4 nights: baseline, equal, result change caught, regression caught)"
