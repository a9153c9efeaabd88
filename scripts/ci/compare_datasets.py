#!/usr/bin/env python3
"""Compares two gearsweep datasets exactly: compare_datasets.py A B [--ignore COL ...]

A and B are dataset directories (for example the union of Slurm shards in one directory, and a
single-machine run of the same spec). Both tables are read from every part file
(DIR/jobs/*.parquet, DIR/sidebands/*.parquet), the non-deterministic columns are dropped
(elapsed_s, plus any --ignore), rows are put in a canonical order (jobs by job_id, sidebands by
job_id, model, stage, k, q, l, then the remaining columns) and every column is compared exactly:
floats bit for bit (jobs are deterministic), nulls as nulls. Also checked: no job id appears
twice in either dataset (a duplicate in A means two shards ran the same job) and both hold the
same job ids. Prints a summary; exit 0 if equal, 1 if different, 2 if a dataset cannot be read.

Independent of gearsweep itself (only pyarrow); a future `gearsweep diff A B` may replace it.
"""
import argparse
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

# Columns whose values differ between two runs of the same job (wall-clock timings).
NONDETERMINISTIC = ["elapsed_s"]
SIDEBAND_KEY = ["job_id", "model", "stage", "k", "q", "l"]
SHOW = 5  # differences shown per column


class Unreadable(Exception):
    pass


def load(dataset: Path, table: str, ignore: list[str]) -> tuple[pa.Table, int]:
    """All part files of one table, dictionary columns decoded, ignored columns dropped."""
    files = sorted((dataset / table).glob("*.parquet"))
    if not files:
        raise Unreadable(f"{dataset}/{table}: no *.parquet part files")
    parts = []
    for f in files:
        try:
            t = pq.read_table(f)
        except Exception as e:  # noqa: BLE001 - report any reader error with the file
            raise Unreadable(f"{f}: {e}") from e
        t = t.drop_columns([c for c in ignore if c in t.column_names])
        # Each part has its own dictionaries; compare the values, not the encoding.
        cols = [pc.cast(c, c.type.value_type) if pa.types.is_dictionary(c.type) else c
                for c in t.columns]
        parts.append(pa.table(cols, names=t.column_names))
    try:
        return pa.concat_tables(parts), len(files)
    except pa.ArrowInvalid as e:
        raise Unreadable(f"{dataset}/{table}: part files have different schemas: {e}") from e


def canonical(t: pa.Table, key: list[str]) -> pa.Table:
    """Rows sorted by the key columns, then by every other sortable column (ties broken)."""
    rest = [c for c in t.column_names
            if c not in key and not pa.types.is_nested(t.schema.field(c).type)]
    order = [(c, "ascending") for c in key + rest if c in t.column_names]
    return t.take(pc.sort_indices(t, sort_keys=order))  # nulls and NaN last


def bits(values: np.ndarray) -> np.ndarray:
    """The IEEE bit patterns of a float array, so that NaN == NaN and 0.0 != -0.0."""
    return np.ascontiguousarray(values, dtype=np.float64).view(np.uint64)


def differing_rows(a: pa.ChunkedArray, b: pa.ChunkedArray) -> np.ndarray:
    """Indices of the rows where two columns of equal length and type differ."""
    a, b = a.combine_chunks(), b.combine_chunks()
    null_a = a.is_null().to_numpy(zero_copy_only=False)
    null_b = b.is_null().to_numpy(zero_copy_only=False)
    diff = null_a != null_b
    both = ~(null_a | null_b)
    if pa.types.is_floating(a.type):
        va = bits(a.fill_null(0.0).to_numpy(zero_copy_only=False))
        vb = bits(b.fill_null(0.0).to_numpy(zero_copy_only=False))
        diff |= both & (va != vb)
    elif pa.types.is_list(a.type) or pa.types.is_large_list(a.type):
        # Lists: equal lengths and equal elements (elements compared recursively).
        la = pc.list_value_length(a).fill_null(0).to_numpy(zero_copy_only=False)
        lb = pc.list_value_length(b).fill_null(0).to_numpy(zero_copy_only=False)
        diff |= both & (la != lb)
        same = np.flatnonzero(both & (la == lb))
        if len(same):
            fa = pc.list_flatten(a.take(pa.array(same)))
            fb = pc.list_flatten(b.take(pa.array(same)))
            bad = np.zeros(len(fa), dtype=bool)
            bad[differing_rows(pa.chunked_array([fa]), pa.chunked_array([fb]))] = True
            owner = np.repeat(same, la[same])  # the row each flattened element belongs to
            diff[np.unique(owner[bad])] = True
    else:
        eq = pc.equal(a, b).fill_null(True).to_numpy(zero_copy_only=False)
        diff |= both & ~eq
    return np.flatnonzero(diff)


def compare_table(name: str, a: pa.Table, b: pa.Table, key: list[str]) -> list[str]:
    """Differences between two canonical tables, as printable lines (empty if equal)."""
    problems = []
    if a.column_names != b.column_names:
        only_a = [c for c in a.column_names if c not in b.column_names]
        only_b = [c for c in b.column_names if c not in a.column_names]
        problems.append(f"{name}: columns differ (only in A: {only_a}, only in B: {only_b}, "
                        f"A order {a.column_names}, B order {b.column_names})")
    if a.num_rows != b.num_rows:
        problems.append(f"{name}: {a.num_rows} rows in A, {b.num_rows} rows in B")
        return problems
    for col in [c for c in a.column_names if c in b.column_names]:
        ca, cb = a.column(col), b.column(col)
        if ca.type != cb.type:
            problems.append(f"{name}.{col}: type {ca.type} in A, {cb.type} in B")
            continue
        rows = differing_rows(ca, cb)
        if len(rows):
            problems.append(f"{name}.{col}: {len(rows)} of {a.num_rows} rows differ")
            for r in rows[:SHOW]:
                where = ", ".join(f"{k}={a.column(k)[int(r)].as_py()}" for k in key
                                  if k in a.column_names)
                problems.append(f"  row {r} ({where}): A={ca[int(r)].as_py()!r} "
                                f"B={cb[int(r)].as_py()!r}")
    return problems


def duplicate_ids(jobs: pa.Table) -> list[int]:
    counts = pc.value_counts(jobs.column("job_id").combine_chunks())
    ids = counts.field("values").to_numpy(zero_copy_only=False)
    n = counts.field("counts").to_numpy(zero_copy_only=False)
    return sorted(int(i) for i in ids[n > 1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", type=Path, help="dataset directory A")
    ap.add_argument("b", type=Path, help="dataset directory B")
    ap.add_argument("--ignore", action="append", default=[], metavar="COL",
                    help="another column to leave out of the comparison (repeatable)")
    args = ap.parse_args()
    ignore = NONDETERMINISTIC + args.ignore

    try:
        jobs_a, nja = load(args.a, "jobs", ignore)
        jobs_b, njb = load(args.b, "jobs", ignore)
        sb_a, nsa = load(args.a, "sidebands", ignore)
        sb_b, nsb = load(args.b, "sidebands", ignore)
    except Unreadable as e:
        print(f"compare_datasets: error: {e}", file=sys.stderr)
        return 2

    problems = []
    for label, jobs in (("A", jobs_a), ("B", jobs_b)):
        dups = duplicate_ids(jobs)
        if dups:
            problems.append(f"jobs: {len(dups)} job id(s) appear more than once in {label} "
                            f"(e.g. {dups[:SHOW]})")
    ids_a = set(jobs_a.column("job_id").to_pylist())
    ids_b = set(jobs_b.column("job_id").to_pylist())
    for label, only in (("A", ids_a - ids_b), ("B", ids_b - ids_a)):
        if only:
            problems.append(f"jobs: {len(only)} job id(s) only in {label} "
                            f"(e.g. {sorted(only)[:SHOW]})")
    for label, sb, ids in (("A", sb_a, ids_a), ("B", sb_b, ids_b)):
        orphans = set(sb.column("job_id").to_pylist()) - ids
        if orphans:
            problems.append(f"sidebands: {len(orphans)} job id(s) in {label} have lines "
                            f"but no jobs row (e.g. {sorted(orphans)[:SHOW]})")

    problems += compare_table("jobs", canonical(jobs_a, ["job_id"]),
                              canonical(jobs_b, ["job_id"]), ["job_id"])
    problems += compare_table("sidebands", canonical(sb_a, SIDEBAND_KEY),
                              canonical(sb_b, SIDEBAND_KEY), SIDEBAND_KEY)

    print(f"compare_datasets: A = {args.a}: {jobs_a.num_rows} jobs, {sb_a.num_rows} sideband "
          f"rows in {nja}+{nsa} part files")
    print(f"compare_datasets: B = {args.b}: {jobs_b.num_rows} jobs, {sb_b.num_rows} sideband "
          f"rows in {njb}+{nsb} part files")
    print(f"compare_datasets: ignored columns: {', '.join(ignore)}")
    if problems:
        for p in problems:
            print(f"compare_datasets: {p}")
        print("compare_datasets: DIFFERENT")
        return 1
    print(f"compare_datasets: EQUAL ({jobs_a.num_rows} jobs, {sb_a.num_rows} sideband rows, "
          f"{jobs_a.num_columns}+{sb_a.num_columns} columns compared exactly)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
