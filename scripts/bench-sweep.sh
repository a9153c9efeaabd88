#!/usr/bin/env bash
# Sweep throughput (issue 14), all figures from one run:
# - three phenomenological sweeps of case 1 end to end into the contract dataset, on 1 and on
#   2 threads: sweeps/bench-stiffness-300k.toml (stiffness grid, 21.6 M rows; the geometry is
#   the same in every job), sweeps/bench-geometry-300k.toml (ring teeth x spacing: the phasing
#   changes with every job) and sweeps/bench-wide-300k.toml (the stiffness grid with
#   harmonics 10, sidebands 20, intermod 5: 108 M rows);
# - each time is the best of REPS runs (default 3), the 1- and 2-thread runs interleaved: the
#   machine is shared and one run's time varies by 20% or more, which would make a ratio of
#   two single runs mostly noise; peak RSS is the largest of those runs;
# - the vectorised numpy + pyarrow peer (scripts/peer_numpy.py) writing the same line table
#   (checked equal to gearsweep's by scripts/test.sh) for each, once, and the ratio;
# - on-disk size of each dataset, and, with OLD=path/to/an/older/gearsweep, the older build's
#   time and size on 2 threads for the same spec (its ratio to today's size);
# - peak RSS at 300 000 and 3 000 000 jobs (sweeps/bench-stiffness-3m.toml; skip with QUICK=1);
# - the machine's own ceiling for the 2-vs-1 ratio, measured in the same run: two sha256sum
#   processes over a 256 MB file against one (no shared state at all). On this 2-vCPU VM it
#   was 1.92x on one day and 1.83x on another, so a sweep's ratio is read against it.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r scripts/requirements.txt
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin=target/release/gearsweep

# run BIN SPEC THREADS -> "seconds rss_kib bytes rows"
run() {
    rm -rf "$work/out"
    local t0 t1 rss
    t0=$(date +%s.%N)
    /usr/bin/env time -f "%M" -o "$work/rss" "$1" run "$2" --out "$work/out" --threads "$3" \
        > "$work/log" 2>&1
    t1=$(date +%s.%N)
    rss=$(tail -n 1 "$work/rss")
    local bytes rows
    bytes=$(du -sb "$work/out/sidebands" "$work/out/jobs" | awk '{s += $1} END {print s}')
    rows=$(grep -o '[0-9]* rows in' "$work/log" | head -n 1 | cut -d' ' -f1 || true)
    echo "$(awk "BEGIN {print $t1 - $t0}") $rss $bytes ${rows:-?}"
}

reps=${REPS:-3}
min() { awk "BEGIN {print ($1 < $2) ? $1 : $2}"; }

# ceiling -> the best of 3 two-process sha256 scalings (the 1- and 2-process runs interleaved)
ceiling() {
    head -c 268435456 /dev/urandom > "$work/rnd"
    local a=1e9 b=1e9 t0 t
    for _ in 1 2 3; do
        t0=$(date +%s.%N)
        sha256sum "$work/rnd" > /dev/null
        t=$(awk "BEGIN {print $(date +%s.%N) - $t0}")
        a=$(min "$a" "$t")
        t0=$(date +%s.%N)
        sha256sum "$work/rnd" > /dev/null &
        sha256sum "$work/rnd" > /dev/null
        wait
        t=$(awk "BEGIN {print $(date +%s.%N) - $t0}")
        b=$(min "$b" "$t")
    done
    rm -f "$work/rnd"
    awk "BEGIN {printf \"%.2f\", 2 * $a / $b}"
}
ceil=$(ceiling)
echo "== machine: two sha256sum processes against one: ${ceil}x (the ceiling of a 2-vs-1 ratio here)"
for spec in sweeps/bench-stiffness-300k.toml sweeps/bench-geometry-300k.toml \
    sweeps/bench-wide-300k.toml; do
    echo "== $spec"
    t1=1e9 t2=1e9 rss1=0 rss2=0
    for _ in $(seq "$reps"); do
        read -r t rss _ rows < <(run "$bin" "$spec" 1)
        t1=$(min "$t1" "$t") rss1=$((rss > rss1 ? rss : rss1))
        read -r t rss bytes2 _ < <(run "$bin" "$spec" 2)
        t2=$(min "$t2" "$t") rss2=$((rss > rss2 ? rss : rss2))
    done
    t0=$(date +%s.%N)
    .venv/bin/python scripts/peer_numpy.py "$spec" "$work/peer.parquet" > "$work/peer.log"
    tp=$(awk "BEGIN {print $(date +%s.%N) - $t0}")
    peer_bytes=$(stat -c %s "$work/peer.parquet")
    rm -f "$work/peer.parquet"
    printf '  gearsweep 1 thread:  %6.2f s (best of %d), peak RSS %4d MiB (%s rows)\n' "$t1" "$reps" $((rss1 / 1024)) "$rows"
    printf '  gearsweep 2 threads: %6.2f s, peak RSS %4d MiB, %.1f MB on disk; 2 vs 1 thread %.2fx (%.0f%% of the machine'"'"'s %sx)\n' \
        "$t2" $((rss2 / 1024)) "$(awk "BEGIN {print $bytes2 / 1e6}")" "$(awk "BEGIN {print $t1 / $t2}")" \
        "$(awk "BEGIN {print 100 * $t1 / $t2 / $ceil}")" "$ceil"
    printf '  numpy + pyarrow peer: %6.2f s (one run; sidebands only, %.1f MB): gearsweep (2 threads) %.1fx faster\n' \
        "$tp" "$(awk "BEGIN {print $peer_bytes / 1e6}")" "$(awk "BEGIN {print $tp / $t2}")"
    if [ -n "${OLD:-}" ]; then
        read -r to _ bytes_o _ < <(run "$OLD" "$spec" 2)
        printf '  older build (%s), 2 threads: %6.2f s, %.1f MB; size today / older %.3f\n' \
            "$OLD" "$to" "$(awk "BEGIN {print $bytes_o / 1e6}")" "$(awk "BEGIN {print $bytes2 / $bytes_o}")"
    fi
done
if [ "${QUICK:-0}" != 1 ]; then
    echo "== peak RSS in the job count (stiffness grid, 2 threads)"
    for spec in sweeps/bench-stiffness-300k.toml sweeps/bench-stiffness-3m.toml; do
        read -r t rss _ rows < <(run "$bin" "$spec" 2)
        printf '  %s: %s rows in %.1f s, peak RSS %d MiB\n' "$spec" "$rows" "$t" $((rss / 1024))
    done
fi
