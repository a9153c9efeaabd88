#!/usr/bin/env bash
# Sweep throughput (issue 14), all figures from one run:
# - three phenomenological sweeps of case 1 end to end into the contract dataset, on 1 and on
#   2 threads: scripts/bench/specs/stiffness-300k.toml (stiffness grid, 21.6 M rows; the geometry is
#   the same in every job), scripts/bench/specs/geometry-300k.toml (ring teeth x spacing: the phasing
#   changes with every job) and scripts/bench/specs/wide-300k.toml (the stiffness grid with
#   harmonics 10, sidebands 20, intermod 5: 108 M rows);
# - REPS rounds (default 3) of each: 1 thread, 2 threads and the vectorised numpy + pyarrow
#   peer (scripts/bench/peer_numpy.py, writing the same line table, checked equal to gearsweep's by
#   scripts/test.sh) back to back. The machine is shared and its speed drifts by 2x over
#   minutes (memory-bound work most), so each ratio is taken within a round and the median
#   of the rounds reported, with each time's best of the rounds; peak RSS is the largest;
# - on-disk size of each dataset, and, with OLD=path/to/an/older/gearsweep, the older build's
#   time and size on 2 threads for the same spec (its ratio to today's size);
# - peak RSS at 300 000 and 3 000 000 jobs (scripts/bench/specs/stiffness-3m.toml; skip with QUICK=1);
# - SPECS="a.toml b.toml" runs those sweeps instead of the three above;
# - the machine's own ceiling for the 2-vs-1 ratio, measured in the same run: two sha256sum
#   processes over a 256 MB file against one (no shared state at all). On this 2-vCPU VM it
#   was 1.92x on one day and 1.83x on another, so a sweep's ratio is read against it;
# - how busy both cores were in the best 2-thread run: (user + system CPU) / (2 x wall).
# "1 thread" is `--threads 1`: one thread computes, encodes and writes (there is no writer
# thread; a sync thread only waits in fsync), so the process uses one core, and "2 threads"
# two.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bash scripts/ci/install.sh python
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin=target/release/gearsweep

# run BIN SPEC THREADS -> "seconds rss_kib bytes rows cpu_seconds"
run() {
    rm -rf "$work/out"
    local t0 t1 rss cpu
    t0=$(date +%s.%N)
    /usr/bin/env time -f "%M %U %S" -o "$work/rss" "$1" run "$2" --out "$work/out" --threads "$3" \
        > "$work/log" 2>&1
    t1=$(date +%s.%N)
    read -r rss cpu < <(tail -n 1 "$work/rss" | awk '{print $1, $2 + $3}')
    local bytes rows
    bytes=$(du -sb "$work/out/sidebands" "$work/out/jobs" | awk '{s += $1} END {print s}')
    rows=$(grep -o '[0-9]* rows in' "$work/log" | head -n 1 | cut -d' ' -f1 || true)
    echo "$(awk "BEGIN {print $t1 - $t0}") $rss $bytes ${rows:-?} $cpu"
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
# median of the arguments
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
specs=${SPECS:-scripts/bench/specs/stiffness-300k.toml scripts/bench/specs/geometry-300k.toml scripts/bench/specs/wide-300k.toml}
for spec in $specs; do
    echo "== $spec"
    t1=1e9 t2=1e9 tp=1e9 rss1=0 rss2=0 busy=0 scale=() peer=()
    for i in $(seq "$reps"); do
        # One round: 1 thread, 2 threads, the peer, back to back, so that the ratios of a
        # round compare runs made under the same load on the host.
        read -r a rss _ rows _ < <(run "$bin" "$spec" 1)
        t1=$(min "$t1" "$a") rss1=$((rss > rss1 ? rss : rss1))
        read -r b rss bytes2 _ cpu < <(run "$bin" "$spec" 2)
        if awk "BEGIN {exit !($b < $t2)}"; then
            busy=$(awk "BEGIN {print $cpu / (2 * $b)}")
        fi
        t2=$(min "$t2" "$b") rss2=$((rss > rss2 ? rss : rss2))
        t0=$(date +%s.%N)
        .venv/bin/python scripts/bench/peer_numpy.py "$spec" "$work/peer.parquet" > "$work/peer.log"
        c=$(awk "BEGIN {print $(date +%s.%N) - $t0}")
        tp=$(min "$tp" "$c")
        peer_bytes=$(stat -c %s "$work/peer.parquet")
        rm -f "$work/peer.parquet"
        scale+=("$(awk "BEGIN {print $a / $b}")")
        peer+=("$(awk "BEGIN {print $c / $b}")")
        printf '  round %d: 1 thread %6.2f s, 2 threads %6.2f s, peer %6.2f s: 2 vs 1 %.2fx, peer / 2 threads %.1fx\n' \
            "$i" "$a" "$b" "$c" "${scale[-1]}" "${peer[-1]}"
    done
    printf '  gearsweep 1 thread:  %6.2f s (best of %d), peak RSS %4d MiB (%s rows)\n' "$t1" "$reps" $((rss1 / 1024)) "$rows"
    printf '  gearsweep 2 threads: %6.2f s (best of %d), peak RSS %4d MiB, %.1f MB on disk; both cores busy %.0f%% of the run\n' \
        "$t2" "$reps" $((rss2 / 1024)) "$(awk "BEGIN {print $bytes2 / 1e6}")" "$(awk "BEGIN {print 100 * $busy}")"
    printf '  numpy + pyarrow peer: %6.2f s (best of %d; sidebands only, %.1f MB)\n' \
        "$tp" "$reps" "$(awk "BEGIN {print $peer_bytes / 1e6}")"
    s2=$(median "${scale[@]}") sp=$(median "${peer[@]}")
    printf '  2 vs 1 thread: %.2fx (median of the rounds; %.0f%% of the machine'"'"'s %sx); gearsweep (2 threads) %.1fx faster than the peer (median of the rounds)\n' \
        "$s2" "$(awk "BEGIN {print 100 * $s2 / $ceil}")" "$ceil" "$sp"
    if [ -n "${OLD:-}" ]; then
        read -r to _ bytes_o _ _ < <(run "$OLD" "$spec" 2)
        printf '  older build (%s), 2 threads: %6.2f s, %.1f MB; size today / older %.3f\n' \
            "$OLD" "$to" "$(awk "BEGIN {print $bytes_o / 1e6}")" "$(awk "BEGIN {print $bytes2 / $bytes_o}")"
    fi
done
if [ "${QUICK:-0}" != 1 ]; then
    echo "== peak RSS in the job count (stiffness grid, 2 threads)"
    for spec in scripts/bench/specs/stiffness-300k.toml scripts/bench/specs/stiffness-3m.toml; do
        read -r t rss _ rows _ < <(run "$bin" "$spec" 2)
        printf '  %s: %s rows in %.1f s, peak RSS %d MiB\n' "$spec" "$rows" "$t" $((rss / 1024))
    done
fi
