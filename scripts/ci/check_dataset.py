#!/usr/bin/env python3
"""Checks that pandas, polars and DuckDB load a gearsweep dataset with the contract's dtypes
(docs/dataset.md), and that the content is consistent. Prints 'N passed, M failed'."""
import json
import sys

import duckdb
import numpy as np
import pandas as pd
import polars as pl
import pyarrow.parquet as pq

passed = 0
failed = 0


def check(name, cond, detail=""):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print(f"FAIL {name} {detail}")


def main(dataset: str, expect_jobs: int) -> None:
    sb = pd.read_parquet(f"{dataset}/sidebands")
    jobs = pd.read_parquet(f"{dataset}/jobs")
    want = {
        "job_id": "uint64", "model": "category", "stage": "uint8", "group": "category",
        "k": "int32", "q": "int32", "l": "int32", "r": "int32", "freq_hz": "float64",
        "amplitude": "float64", "phase_rad": "float64", "phasing": "float64",
        "sensor": "uint8", "sensor_amplitude": "float64", "sensor_phase_rad": "float64",
        "shared": "uint16",
    }
    for col, dt in want.items():
        check(f"pandas sidebands.{col}", col in sb and str(sb[col].dtype) == dt,
              str(sb[col].dtype) if col in sb else "missing")
    check("pandas jobs.job_id", str(jobs["job_id"].dtype) == "uint64")
    check("pandas jobs.status", str(jobs["status"].dtype) == "category")
    check("pandas jobs.stage1_group", str(jobs["stage1_group"].dtype) == "category")
    for col in ["elapsed_s", "stage1_carrier_hz", "stage1_mesh_hz"]:
        check(f"pandas jobs.{col}", str(jobs[col].dtype) == "float64", str(jobs[col].dtype))
    check("every job once", len(jobs) == expect_jobs and jobs["job_id"].is_unique,
          f"{len(jobs)} rows")
    check("groups are A-D", set(sb["group"].astype(str)) <= {"A", "B", "C", "D"})
    check("phasing in [0, 1]", sb["phasing"].between(0, 1 + 1e-12).all())
    check("lines belong to jobs", set(sb["job_id"]) <= set(jobs["job_id"]))
    # The sensor reading: rows of one job, model and sensor at one frequency (1e-9 relative)
    # share one reading and count each other.
    key = sb[["job_id", "model", "sensor"]].astype(str).agg("|".join, axis=1)
    fbin = np.round(np.log(sb["freq_hz"].clip(lower=1e-300)) / 1e-9).astype("int64").astype(str)
    groups = sb.groupby(key + "|" + fbin, observed=True)
    check("shared counts the rows at a frequency", (groups["shared"].transform("size") == sb["shared"]).all())
    check("rows at a frequency read one value", (groups["sensor_amplitude"].transform("nunique") == 1).all())
    check("the sensor reading is finite", np.isfinite(sb["sensor_amplitude"]).all()
          and (sb["sensor_amplitude"] >= 0).all())

    psb = pl.read_parquet(f"{dataset}/sidebands/*.parquet")
    pj = pl.read_parquet(f"{dataset}/jobs/*.parquet")
    pw = {"job_id": pl.UInt64, "model": pl.Categorical, "stage": pl.UInt8,
          "group": pl.Categorical, "k": pl.Int32, "q": pl.Int32, "l": pl.Int32, "r": pl.Int32,
          "freq_hz": pl.Float64, "amplitude": pl.Float64}
    for col, dt in pw.items():
        check(f"polars sidebands.{col}", psb.schema[col] == dt, str(psb.schema[col]))
    check("polars jobs.status", pj.schema["status"] == pl.Categorical, str(pj.schema["status"]))
    if "stage1_spacing_deg" in pj.columns:
        check("polars jobs.stage1_spacing_deg", pj.schema["stage1_spacing_deg"] == pl.List(pl.Float64),
              str(pj.schema["stage1_spacing_deg"]))
    check("polars and pandas agree", psb.height == len(sb) and pj.height == len(jobs))

    # DuckDB reads the part globs of both tables: the same rows, the dictionary strings as
    # text, and the same values (a sum per group and stage, to rounding).
    con = duckdb.connect()
    sbg = f"{dataset}/sidebands/*.parquet"
    jg = f"{dataset}/jobs/*.parquet"
    n_sb, n_ids = con.execute(f"select count(*), count(distinct job_id) from read_parquet('{sbg}')").fetchone()
    n_jobs = con.execute(f"select count(*) from read_parquet('{jg}')").fetchone()[0]
    check("duckdb row counts", n_sb == len(sb) and n_jobs == len(jobs)
          and n_ids == sb["job_id"].nunique(), f"{n_sb} {n_jobs}")
    types = {r[0]: r[1] for r in con.execute(f"describe select * from read_parquet('{sbg}')").fetchall()}
    check("duckdb sidebands types", types.get("group") == "VARCHAR" and types.get("job_id") == "UBIGINT"
          and types.get("k") == "INTEGER" and types.get("amplitude") == "DOUBLE", str(types))
    dsum = con.execute(f"select \"group\", stage, sum(amplitude) from read_parquet('{sbg}') "
                       "group by all order by all").fetchall()
    psum = sb.groupby([sb["group"].astype(str), "stage"], observed=True)["amplitude"].sum()
    check("duckdb and pandas agree on the values",
          len(dsum) == len(psum) and all(np.isclose(v, psum[(g, st)], rtol=1e-12, atol=0) for g, st, v in dsum))

    meta = pq.ParquetFile(next(__import__("pathlib").Path(dataset, "sidebands").glob("*.parquet"))).metadata.metadata
    manifest = json.load(open(f"{dataset}/manifest.json"))
    check("footer spec hash", meta.get(b"gearsweep.spec_hash", b"").decode() == manifest["spec_hash"])
    check("footer format version", meta.get(b"gearsweep.format_version") == b"3")
    # Units in the Arrow field metadata (docs/dataset.md), as pyarrow reads them back.
    import pathlib
    units, metas = {}, {}
    for table in ("sidebands", "jobs"):
        schema = pq.read_schema(next(pathlib.Path(dataset, table).glob("*.parquet")))
        units.update({f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in schema})
        metas.update({f.name: {k.decode(): v.decode() for k, v in (f.metadata or {}).items()} for f in schema})
    check("field units", units["freq_hz"] == "Hz" and units["phase_rad"] == "rad"
          and units["elapsed_s"] == "s" and units["stage1_mesh_hz"] == "Hz"
          and units["amplitude"] == "1 (phenomenological); N (lumped)" and units["k"] == "", str(units))
    # The amplitude's unit depends on the row's model: one key per model.
    check("amplitude unit per model", metas["amplitude"].get("unit.phenomenological") == "1"
          and metas["amplitude"].get("unit.lumped") == "N", str(metas["amplitude"]))

    # Physics spot check: group A stage-1 lines obey the selection rule (k Zr + q + l Zr2) mod N = 0.
    # (Fault-free lines only; a planet fault breaks the planet symmetry by design.)
    healthy = jobs["job_id"]
    if "stage1_fault_member" in jobs.columns and "stage1_fault_depth" in jobs.columns:
        healthy = jobs[(jobs["stage1_fault_member"].astype(str) != "planet") | (jobs["stage1_fault_depth"] == 0)]["job_id"]
    a = sb[(sb["stage"] == 1) & (sb["group"] == "A") & (sb["model"] == "phenomenological") & (sb["r"] == 0) & sb["job_id"].isin(healthy)].merge(jobs[["job_id", "stage1_ring_teeth", "stage2_ring_teeth", "stage1_planets"]], on="job_id")
    if len(a):
        rule = (a["k"] * a["stage1_ring_teeth"] + a["q"] + a["l"] * a["stage2_ring_teeth"]) % a["stage1_planets"]
        check("group A selection rule in the data", (rule == 0).all())

    # Tooth faults (format 2): the labels are in the jobs table; depth 0 means no fault lines,
    # a sun or planet fault of depth > 0 has fault lines (r != 0), a ring fault none (its
    # fault frequency is fc: its lines are the carrier sidebands).
    if "stage1_fault_depth" in jobs.columns:
        lab = sb.merge(jobs[["job_id", "stage1_fault_depth"] + (["stage1_fault_member"] if "stage1_fault_member" in jobs.columns else [])], on="job_id")
        check("depth 0: no fault lines", (lab[lab["stage1_fault_depth"] == 0]["r"] == 0).all())
        if "stage1_fault_member" in lab.columns:
            member = lab["stage1_fault_member"].astype(str)
            for m in ["sun", "planet"]:
                sel = lab[(member == m) & (lab["stage1_fault_depth"] > 0)]
                if len(sel):
                    check(f"{m} faults have fault lines", (sel["r"] != 0).any())
                    model = sel["model"].astype(str)
                    ph = sel[(model == "phenomenological") & (sel["r"] != 0)]
                    check(f"{m} phenomenological fault lines are stage-1 lines", (ph["stage"] == 1).all())
                    lu = sel[model == "lumped"]
                    if len(lu) and (lu["stage"] == 2).any():
                        # The lumped stage 2 carries stage 1's fault orders through the shaft.
                        check(f"{m} faults reach the lumped stage-2 lines", ((lu["stage"] == 2) & (lu["r"] != 0)).any())
            ring = lab[member == "ring"]
            check("ring faults have no r != 0 lines", (ring["r"] == 0).all())
            # The label column: the fault in effect (none at depth 0; planetN names the planet).
            want = jobs["stage1_fault_member"].astype(str).where(jobs["stage1_fault_depth"] > 0, "none")
            want = want.where(want != "planet", "planet1")
            check("stage1_fault labels the fault in effect", (jobs["stage1_fault"].astype(str) == want).all())

    if "lumped" in set(sb["model"].astype(str)):
        check("pandas jobs.lumped_steps", str(jobs["lumped_steps"].dtype) in ("uint64", "UInt64"), str(jobs["lumped_steps"].dtype))
        ok = jobs[jobs["status"] == "ok"]
        check("lumped jobs record their DOF", (ok["lumped_dof"] > 0).all())
        nm = ok[ok["lumped_method"].astype(str) == "newmark"]
        hb = ok[ok["lumped_method"].astype(str) == "harmonic-balance"]
        check("newmark jobs record their steps", (nm["lumped_steps"] > 0).all())
        check(
            "harmonic-balance jobs record orders and iterations, no steps",
            (hb["lumped_steps"] == 0).all()
            and (hb["lumped_harmonics_k"] > 0).all()
            and (hb["lumped_iterations"] > 0).all()
            and (hb["lumped_residual"] < 1e-9).all(),
        )
        check("lumped jobs record their method", set(ok["lumped_method"].astype(str)) <= {"newmark", "harmonic-balance"})
        check("lumped jobs record their capacitance fallbacks", (ok["lumped_capacitance_fallbacks"] >= 0).all() and str(jobs["lumped_capacitance_fallbacks"].dtype) in ("uint64", "UInt64"))
        lum = sb[sb["model"] == "lumped"]
        phe = sb[sb["model"] == "phenomenological"]
        # Lumped rows hold every line of the output range; phenomenological ones only the
        # lines the planet phasing does not cancel.
        check("lumped rows are a superset of phenomenological lines", len(lum) >= len(phe) and len(phe) > 0)
        # Lumped stage-2 rows also carry the stage-1 mesh orders (l != 0); phenomenological
        # stage-2 rows have l = 0 only.
        if (sb["stage"] == 2).any():
            check("lumped stage-2 rows carry stage-1 orders", (lum[lum["stage"] == 2]["l"] != 0).any())
            check("phenomenological stage-2 rows have l = 0", (phe[phe["stage"] == 2]["l"] == 0).all())
    import os
    if os.path.isdir(f"{dataset}/signals"):
        check_signals(dataset, jobs)
    print(f"python dataset checks: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


def check_signals(dataset, jobs):
    """The `signals` table (`[output] signals`): pandas and polars load it, one row per ok job
    and model (the lumped model: at most one, none where its solve failed), labels equal to the
    jobs table's, every list `samples` long, a 5% tachometer, and, without noise, jobs of one
    design with the same fault in effect have the same samples while a fault changes them."""
    import glob
    if not glob.glob(f"{dataset}/signals/*.parquet"):
        check("signals parts exist", False, "an empty signals directory")
        return
    sig = pd.read_parquet(f"{dataset}/signals")
    plsig = pl.read_parquet(f"{dataset}/signals/*.parquet")
    check("polars signals rows", plsig.height == len(sig))
    if len(sig) == 0:
        check("signals rows exist", False)
        return
    check("pandas signals.job_id", str(sig["job_id"].dtype) == "uint64")
    check("pandas signals.model", str(sig["model"].dtype) == "category")
    check("pandas signals.stage1_group", str(sig["stage1_group"].dtype) == "category")
    x = np.stack(plsig["sensor"].to_numpy())
    check("polars signals.sensor stacks to a float64 matrix", x.dtype == np.float64 and x.shape == (len(sig), int(sig["samples"].iloc[0])))
    check("lists are samples long", all(len(v) == n for v, n in zip(sig["sensor"], sig["samples"])) and all(len(v) == n for v, n in zip(sig["tach"], sig["samples"])))
    with open(f"{dataset}/manifest.json") as f:
        models = json.load(f)["spec_resolved"]["models"]
    ok = jobs[jobs["status"] == "ok"]
    for m in models:
        rows = sorted(sig[sig["model"].astype(str) == m]["job_id"])
        if m == "phenomenological":
            check("one phenomenological row per ok job", rows == sorted(ok["job_id"]))
        else:
            check(f"{m} rows: at most one per ok job", len(set(rows)) == len(rows) and set(rows) <= set(ok["job_id"]))
    check("no rows of failed or infeasible jobs", set(sig["job_id"]) <= set(ok["job_id"]))
    lab = sig.merge(jobs, on="job_id", suffixes=("", "_job"))
    check("signals carry the jobs' group", (lab["stage1_group"].astype(str) == lab["stage1_group_job"].astype(str)).all())
    check("signals carry the jobs' fault", (lab["stage1_fault"].astype(str) == lab["stage1_fault_job"].astype(str)).all())
    if "stage1_fault_depth_job" in lab.columns:
        check("signals carry the fault depth", np.allclose(lab["stage1_fault_depth"], lab["stage1_fault_depth_job"].where(lab["stage1_fault"].astype(str) != "none", 0.0)))
    # The swept parameters' columns (gearsweep 0.1 datasets since issue 28): the jobs' values.
    labels = {"job_id", "stage1_group", "stage1_fault", "stage1_fault_depth", "stage2_group", "stage2_fault", "stage2_fault_depth"}
    for c in [c for c in sig.columns if c not in labels and f"{c}_job" in lab.columns]:
        check(f"signals carry the swept {c}", (lab[c].astype(str) == lab[f"{c}_job"].astype(str)).all())
    check("tachometer: 0 or 1", all(set(np.unique(v)) <= {0.0, 1.0} for v in sig["tach"]))
    # A 5% duty over whole revolutions; a part revolution moves it by at most 1 / revolutions.
    for v in sig["tach"]:
        revs = int(np.sum(np.diff(v) > 0)) + int(v[0] > 0)
        if revs >= 3:
            check("tachometer: 5% duty", abs(np.mean(v) - 0.05) <= 1.0 / revs + 1e-3, f"{np.mean(v)} over {revs} revolutions")
    rms = np.array([np.sqrt(np.mean(np.square(v))) for v in sig["sensor"]])
    check("sensor signals are not silent", (rms > 0).all() and np.isfinite(rms).all())
    # Without noise, jobs of one design (every jobs column but the fault's own parameters and
    # the run's bookkeeping) with no fault in effect have the same samples; a fault changes them.
    if sig["noise_snr_db"].isna().all():
        skip = {"job_id", "status", "error", "warnings", "elapsed_s", "stage1_fault", "stage2_fault"}
        design_cols = [c for c in jobs.columns if c not in skip and "fault_" not in c]
        key = jobs.set_index("job_id")[design_cols].astype(str).agg("|".join, axis=1)
        lab["design"] = lab["job_id"].map(key)
        for model, by_model in lab.groupby(lab["model"].astype(str)):
            for design, g in by_model.groupby("design"):
                fault = g["stage1_fault"].astype(str) + "/" + g.get("stage2_fault", pd.Series("", index=g.index)).astype(str)
                healthy = g[fault.str.fullmatch("none/(none)?")]
                if len(healthy) > 1:
                    ref = healthy["sensor"].iloc[0]
                    check(f"{model}: healthy signals of one design agree", all(np.array_equal(ref, v) for v in healthy["sensor"]))
                faulty = g[~fault.str.fullmatch("none/(none)?")]
                if len(healthy) and len(faulty):
                    ref = healthy["sensor"].iloc[0]
                    check(f"{model}: faults change the signal", all(not np.array_equal(ref, v) for v in faulty["sensor"]))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
