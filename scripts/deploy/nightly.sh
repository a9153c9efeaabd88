#!/usr/bin/env bash
# The nightly benchmark run: build, run the criterion benches (Newmark step, phenomenological
# design), run the nightly sweep, compare its results with the previous night's dataset
# (`gearsweep diff`) and its figures with a kept baseline, write a dated Markdown report and
# append one row to a history file. Exits 1 on a result change or on a regression beyond the
# threshold, 0 otherwise (2 on a setup error). One closing line says which.
#
#   scripts/deploy/nightly.sh
#
# Environment:
#   NIGHTLY_DIR        where nights are kept (default out/nightly):
#                      DIR/DATE/data (the dataset), DIR/DATE/report.md, DIR/DATE/figures.json,
#                      DIR/history.jsonl (one JSON object per night), DIR/baseline.json
#   NIGHTLY_SPEC       the sweep (default sweeps/nightly.toml)
#   NIGHTLY_DATE       the night's label (default: today, UTC, YYYY-MM-DD); a night already
#                      run is run again from scratch
#   NIGHTLY_THRESHOLD  allowed relative worsening of a figure against the baseline (default
#                      0.25: jobs/s, rows/s 25 % lower, or a time per step / design, or the
#                      peak RSS 25 % higher, is a regression)
#   NIGHTLY_QUICK=1    short criterion measurements (for tests of this script)
#   NIGHTLY_SET_BASELINE=1  make this night's figures the baseline (the first night always
#                      does); the baseline otherwise stays as kept
#   NIGHTLY_THREADS    threads of the sweep (default: all cores)
set -euo pipefail
cd "$(dirname "$0")/../.."

DIR=${NIGHTLY_DIR:-out/nightly}
SPEC=${NIGHTLY_SPEC:-sweeps/nightly.toml}
DATE=${NIGHTLY_DATE:-$(date -u +%F)}
THRESHOLD=${NIGHTLY_THRESHOLD:-0.25}
G=target/release/gearsweep
say() { echo "nightly: $*"; }
die() {
    say "ERROR: $*"
    exit 2
}

[[ $DATE =~ ^[0-9A-Za-z._-]+$ ]] || die "NIGHTLY_DATE '$DATE' is not a plain label"
[[ -f $SPEC ]] || die "spec $SPEC not found"
command -v python3 >/dev/null || die "python3 is needed for the report"
mkdir -p "$DIR"
# The night is made in a temporary directory and moved into place at the end: a failed
# re-run of a date keeps the night that was there.
FINAL=$DIR/$DATE
NIGHT=$DIR/.$DATE.tmp
rm -rf "$NIGHT"
mkdir -p "$NIGHT"
trap 'rm -rf "$NIGHT"' EXIT

say "build"
cargo build --release --quiet
VERSION="$($G --version | awk '{print $2}')+$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"

say "criterion benches"
crit_args=()
if [[ ${NIGHTLY_QUICK:-0} == 1 ]]; then
    crit_args=(--warm-up-time 0.2 --measurement-time 0.5 --sample-size 10)
fi
cargo bench --quiet --bench newmark -- "${crit_args[@]}" >"$NIGHT/bench-newmark.txt" 2>&1 \
    || die "cargo bench --bench newmark failed (see $NIGHT/bench-newmark.txt)"
cargo bench --quiet --bench phenomenological -- "${crit_args[@]}" >"$NIGHT/bench-pheno.txt" 2>&1 \
    || die "cargo bench --bench phenomenological failed (see $NIGHT/bench-pheno.txt)"

say "sweep $SPEC"
threads=()
[[ -n ${NIGHTLY_THREADS:-} ]] && threads=(--threads "$NIGHTLY_THREADS")
# stderr carries the summary line (jobs/s, rows/s, peak RSS); not --quiet
if ! "$G" run "$SPEC" --out "$NIGHT/data" "${threads[@]}" 2>"$NIGHT/run.txt"; then
    cat "$NIGHT/run.txt" >&2
    die "the sweep failed (see $NIGHT/run.txt)"
fi

# The previous night: the latest earlier night whose dataset is complete (a night whose
# sweep died is skipped).
PREV=""
for d in $(ls -1 "$DIR" | sort); do
    [[ $d == "$DATE" || $d == .* || ! -f $DIR/$d/data/manifest.json ]] && continue
    [[ $d < $DATE ]] || continue
    "$G" status "$DIR/$d/data" >/dev/null 2>&1 && PREV=$d
done
diff_code=none
if [[ -n $PREV ]]; then
    say "diff with $PREV"
    set +e
    "$G" diff "$DIR/$PREV/data" "$NIGHT/data" --json >"$NIGHT/diff.json" 2>"$NIGHT/diff.txt"
    diff_code=$?
    set -e
    ((diff_code <= 1)) || die "gearsweep diff failed: $(cat "$NIGHT/diff.txt")"
fi

# The report. The Python part exits 0 (pass), 3 (result change or regression) or anything
# else on an error of its own (exit 2 here).
set +e
python3 - "$DIR" "$DATE" "$PREV" "$diff_code" "$THRESHOLD" "$VERSION" "$SPEC" \
    "${NIGHTLY_SET_BASELINE:-0}" "$NIGHT" "$FINAL" <<'PY'
import json, os, re, sys

dir_, date, prev, diff_code, threshold, version, spec, set_baseline, night, final = sys.argv[1:]
threshold = float(threshold)


def criterion_ns(name):
    """Mean time of a criterion benchmark, ns (criterion keeps it in
    target/criterion/<group_function>/new/estimates.json, '/' of the id written as '_')."""
    path = os.path.join("target", "criterion", name.replace("/", "_"), "new", "estimates.json")
    with open(path) as f:
        return json.load(f)["mean"]["point_estimate"]


run = open(os.path.join(night, "run.txt")).read()
m = re.search(r"\(([\d.]+) jobs/s, ([\d.]+) rows/s\)(?:, peak RSS ([\d.]+) MiB)?", run)
if not m:
    print(f"nightly: ERROR: no summary line in {night}/run.txt")
    sys.exit(2)
figures = {
    "jobs_per_s": float(m.group(1)),
    "rows_per_s": float(m.group(2)),
    "peak_rss_mib": float(m.group(3)) if m.group(3) else None,
    "newmark_step_us": criterion_ns("newmark/case1-72dof/fast-step") / 1e3,
    "newmark_plain_step_us": criterion_ns("newmark/case1-72dof/plain-step") / 1e3,
}
for d in sorted(os.listdir(os.path.join("target", "criterion"))):
    if d.startswith("phenomenological_") and os.path.exists(
            os.path.join("target", "criterion", d, "new", "estimates.json")):
        key = "pheno_" + re.sub(r"[^0-9A-Za-z]+", "_", d[len("phenomenological_"):]) + "_us"
        figures[key] = criterion_ns(d) / 1e3
json.dump(figures, open(os.path.join(night, "figures.json"), "w"), indent=2)

# Higher is better for rates; lower for times and memory.
better_high = {"jobs_per_s", "rows_per_s"}
baseline_path = os.path.join(dir_, "baseline.json")
if set_baseline == "1" or not os.path.exists(baseline_path):
    json.dump({"date": date, "version": version, "figures": figures},
              open(baseline_path, "w"), indent=2)
baseline = json.load(open(baseline_path))
regressions = []
rows = []
for k, v in figures.items():
    b = baseline["figures"].get(k)
    if v is None or b in (None, 0):
        rows.append((k, v, b, None, ""))
        continue
    change = v / b - 1.0
    worse = -change if k in better_high else change
    flag = "REGRESSION" if worse > threshold else ""
    if flag:
        regressions.append(f"{k}: {v:.4g} against baseline {b:.4g} ({change:+.1%})")
    rows.append((k, v, b, change, flag))

diff = None
if diff_code != "none":
    diff = json.load(open(os.path.join(night, "diff.json")))
result_change = diff is not None and not diff["agree"]

with open(os.path.join(night, "report.md"), "w") as f:
    f.write(f"# gearsweep nightly {date}\n\nversion {version}, spec `{spec}`\n\n")
    f.write(f"## Results\n\n")
    if diff is None:
        f.write("No previous night to compare with (first night).\n\n")
    else:
        j, l = diff["jobs"], diff["lines"]
        f.write(f"Against {prev}: **{'AGREE' if diff['agree'] else 'CHANGED'}**; jobs "
                f"{j['compared']} compared, {j['changed']} changed, {j['removed']} removed, "
                f"{j['added']} added; lines {l['compared']} compared, {l['changed']} changed, "
                f"{l['removed']} removed, {l['added']} added.\n\n")
        for d in diff["largest"]:
            r = d["relative"]
            r = f"{r:.3g}" if isinstance(r, (int, float)) else str(r)
            f.write(f"- {d['place']}: {d['a']} -> {d['b']} (relative {r})\n")
        f.write("\n")
    f.write(f"## Figures (baseline {baseline['date']}, threshold {threshold:.0%})\n\n")
    f.write("| figure | tonight | baseline | change | |\n|---|---|---|---|---|\n")
    for k, v, b, change, flag in rows:
        fmt = lambda x: "-" if x is None else f"{x:.4g}"
        ch = "-" if change is None else f"{change:+.1%}"
        f.write(f"| {k} | {fmt(v)} | {fmt(b)} | {ch} | {flag} |\n")
    f.write("\n")
    if regressions:
        f.write("## Regressions\n\n" + "".join(f"- {r}\n" for r in regressions))

row = {"date": date, "version": version, **figures, "result_change": result_change,
       "previous": prev or None, "regressions": regressions}
# One row per night: a re-run of a date replaces its row.
history = os.path.join(dir_, "history.jsonl")
rows_kept = []
if os.path.exists(history):
    rows_kept = [l for l in open(history) if l.strip() and json.loads(l).get("date") != date]
with open(history + ".tmp", "w") as f:
    f.writelines(rows_kept)
    f.write(json.dumps(row) + "\n")
os.replace(history + ".tmp", history)

verdict = []
if result_change:
    verdict.append(f"results changed against {prev}")
if regressions:
    verdict.append(f"{len(regressions)} regression(s): " + "; ".join(regressions))
status = "FAIL" if verdict else "PASS"
print(f"nightly: {status} {date}: " + ("; ".join(verdict) if verdict else
      f"{figures['jobs_per_s']:.0f} jobs/s, {figures['rows_per_s']:.0f} rows/s, "
      f"Newmark step {figures['newmark_step_us']:.2f} us"
      + ("" if diff is None else f", results equal to {prev}"))
      + f" (report {final}/report.md)")
sys.exit(3 if verdict else 0)
PY
code=$?
set -e
case $code in
0 | 3)
    rm -rf "$FINAL"
    mv "$NIGHT" "$FINAL"
    [[ $code == 0 ]] && exit 0 || exit 1
    ;;
*)
    say "ERROR: the report failed (exit $code); the night is not kept"
    exit 2
    ;;
esac
