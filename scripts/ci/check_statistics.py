#!/usr/bin/env python3
"""Checks gearsweep's statistics against the libraries engineers use (run by scripts/test.sh).

1. Sensitivity: a `design = "saltelli"` sweep is run; its outputs, read from the Parquet
   tables with pandas (a missing line row is amplitude 0), are fed to SALib 1.6's
   `sobol.analyze(problem, Y, calc_second_order=False)`. `gearsweep sensitivity --json` must
   give the same S1 and ST to 1e-9, and bootstrap intervals of the same size (different
   random draws: within a factor 1.8). The jobs table must hold SALib's row structure: AB_j
   equals A except axis j, which equals B's.
2. Tolerances: a `[tolerances]` sweep with zero standard deviations must reproduce the
   nominal design (every line identical); `gearsweep summary --json` must equal numpy's
   mean and percentiles of the same lines per group and per value of the --by column.

Usage: check_statistics.py GEARSWEEP WORKDIR
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from SALib.analyze import sobol


def run(gs, *args):
    out = subprocess.run([gs, *args], check=True, capture_output=True, text=True)
    return out.stdout


def lines_of(ds, model, stage, k, q, l):
    """The sensor's reading of one line per job id (what the dataset commands read by default;
    0 where the job has no row), each job's strongest reading, and the job table."""
    jobs = pd.read_parquet(ds / "jobs").sort_values("job_id").reset_index(drop=True)
    sb = pd.read_parquet(ds / "sidebands")
    sel = sb[(sb.model == model) & (sb.stage == stage) & (sb.k == k) & (sb.q == q) & (sb.l == l)]
    amp = sel.set_index("job_id")["sensor_amplitude"]
    top = sb[sb.model == model].groupby("job_id")["sensor_amplitude"].max()
    a = jobs.job_id.map(amp).fillna(0.0).to_numpy()
    t = jobs.job_id.map(top).fillna(0.0).to_numpy()
    return jobs, a, t


def check_sensitivity(gs, work):
    spec = work / "saltelli.toml"
    spec.write_text(
        """
name = "saltelli-check"
base = "feki2017-case1"
design = "saltelli"
samples = 256
seed = 11
[gearbox]
assembly = "warn"
[[axis]]
param = "stage1.ring_teeth"
range = { from = 140, to = 160 }
[[axis]]
param = "stage1.spacing_deg"
values = [[0, 120, 240], [0, 118, 242], [0, 121, 241], [0, 115, 235]]
[[axis]]
param = "stage1.sun_mesh_stiffness"
range = { from = 1.0e8, to = 8.0e8, scale = "log" }
"""
    )
    ds = work / "saltelli"
    run(gs, "run", str(spec), "--out", str(ds), "--quiet")
    d = 3
    jobs, a, t = lines_of(ds, "phenomenological", 1, 1, 1, 0)
    assert len(jobs) == 256 * (d + 2), len(jobs)
    assert (jobs.status == "ok").all()
    # SALib's row structure: per base row A, AB_1..AB_D, B.
    cols = ["stage1_ring_teeth", "stage1_spacing_deg", "stage1_sun_mesh_stiffness"]
    for b in range(0, 256, 17):
        rows = jobs.iloc[b * (d + 2) : (b + 1) * (d + 2)]
        A, B = rows.iloc[0], rows.iloc[d + 1]
        for j in range(d):
            ab = rows.iloc[1 + j]
            for i, c in enumerate(cols):
                want = B[c] if i == j else A[c]
                assert np.array_equal(np.asarray(ab[c]), np.asarray(want)), (b, j, c)
    problem = {"num_vars": d, "names": ["stage1.ring_teeth", "stage1.spacing_deg",
                                        "stage1.sun_mesh_stiffness"],
               "bounds": [[0, 1]] * d}
    for metric in ["amplitude", "db"]:
        if metric == "amplitude":
            y = a
        else:
            with np.errstate(divide="ignore"):
                y = np.where((a > 0) & (t > 0), 20 * np.log10(a / np.where(t > 0, t, 1)), -300.0)
            y = np.maximum(y, -300.0)
        ref = sobol.analyze(problem, y, calc_second_order=False, seed=5)
        got = json.loads(run(gs, "sensitivity", str(ds), "--line", "1,1,0", "--metric", metric,
                             "--json"))
        assert got["base_rows"] == 256, got["base_rows"]
        for j, p in enumerate(got["parameters"]):
            assert p["param"] == problem["names"][j]
            for key in ["S1", "ST"]:
                diff = abs(p[key] - ref[key][j])
                assert diff < 1e-9, f"{metric} {p['param']} {key}: {p[key]} vs SALib {ref[key][j]}"
            for key in ["S1_conf", "ST_conf"]:
                r = p[key] / ref[key][j] if ref[key][j] > 0 else 1.0
                assert 1 / 1.8 < r < 1.8, f"{metric} {p['param']} {key}: {p[key]} vs {ref[key][j]}"
        print(f"sensitivity ({metric}): S1 and ST equal SALib's to 1e-9; "
              + ", ".join(f"{p['param']} S1={p['S1']:.3f} ST={p['ST']:.3f}"
                          for p in got["parameters"]))


def check_tolerances(gs, work):
    nominal = work / "nominal.toml"
    nominal.write_text(
        """
base = "feki2017-case1"
[[axis]]
param = "stage1.ring_mesh_stiffness"
values = [1.5e8, 3.0e8]
"""
    )
    zero = work / "zero.toml"
    zero.write_text(nominal.read_text() + """
[tolerances]
replicates = 3
seed = 1
"stage1.spacing_deg" = { sd = 0.0 }
"stage1.load_share" = { sd = 0.0 }
"stage1.ring_mesh_stiffness" = { rel_sd = 0.0 }
""")
    run(gs, "run", str(nominal), "--out", str(work / "nominal"), "--quiet")
    run(gs, "run", str(zero), "--out", str(work / "zero"), "--quiet")
    n = pd.read_parquet(work / "nominal" / "sidebands").sort_values(["job_id", "stage", "k", "q", "l"])
    z = pd.read_parquet(work / "zero" / "sidebands").sort_values(["job_id", "stage", "k", "q", "l"])
    zj = pd.read_parquet(work / "zero" / "jobs").sort_values("job_id")
    assert list(zj.replicate) == [0, 1, 2, 0, 1, 2] and list(zj.design_point) == [0, 0, 0, 1, 1, 1]
    assert (zj.stage1_group == zj.stage1_nominal_group).all()
    for job in range(6):
        a = n[n.job_id == job // 3][["stage", "k", "q", "l", "amplitude", "phase_rad"]].to_numpy()
        b = z[z.job_id == job][["stage", "k", "q", "l", "amplitude", "phase_rad"]].to_numpy()
        assert np.array_equal(a, b), f"job {job} differs from its design point"
    print("tolerances: zero standard deviations reproduce the nominal design line for line")

    spec = work / "tol.toml"
    spec.write_text(
        """
base = "feki2017-case1"
[gearbox]
assembly = "warn"
[[axis]]
param = "stage1.ring_teeth"
values = [150, 152]
[tolerances]
replicates = 60
seed = 3
"stage1.spacing_deg" = { sd = 0.05 }
"stage1.load_share" = { sd = 0.03 }
"""
    )
    ds = work / "tol"
    run(gs, "run", str(spec), "--out", str(ds), "--quiet")
    jobs, a, t = lines_of(ds, "phenomenological", 1, 1, 1, 0)
    got = json.loads(run(gs, "summary", str(ds), "--line", "1,1,0", "--by", "stage1.ring_teeth",
                         "--by", "stage1_nominal_group", "--json"))
    with np.errstate(divide="ignore"):
        db = np.maximum(np.where(a > 0, 20 * np.log10(a / np.where(t > 0, t, 1)), -300.0), -300.0)
    keys = {"group": jobs.stage1_group.astype(str), "stage1_ring_teeth": jobs.stage1_ring_teeth.astype(str),
            "stage1_nominal_group": jobs.stage1_nominal_group.astype(str)}
    checked = 0
    for row in got["rows"]:
        mask = (keys[row["by"]] == row["value"]).to_numpy() & (jobs.status == "ok").to_numpy()
        assert row["count"] == mask.sum(), row
        for name, x in [("amplitude", a[mask]), ("level_db", db[mask])]:
            s = row[name]
            want = [x.mean(), *np.percentile(x, [5, 25, 50, 75, 95]), x.min(), x.max()]
            have = [s["mean"], s["p5"], s["p25"], s["p50"], s["p75"], s["p95"], s["min"], s["max"]]
            assert np.allclose(have, want, rtol=1e-12, atol=1e-12 * abs(x).max()), (row, want)
        checked += 1
    assert checked >= 4, got
    print(f"summary: {checked} rows equal numpy's mean and percentiles")


def main():
    gs, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    check_sensitivity(gs, work)
    check_tolerances(gs, work)


if __name__ == "__main__":
    main()
