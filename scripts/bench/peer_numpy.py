#!/usr/bin/env python3
"""The peer of scripts/bench/sweep.sh (issue 14): what a user would write instead of gearsweep.

A vectorised numpy implementation of the phenomenological line table of the paper's case 1
(docs/models/phenomenological.md, the lines: line (k, q, l) of a stage has the complex amplitude
alpha_q e^{-j q theta1} beta_k g_l S with the planet phasing sum
S = sum_i W_i e^{-j [(k Zr + q) psi_i + l Zr2 psi_i2]}), for a grid spec over
stage1.ring_teeth, stage1.spacing_deg and the mesh stiffnesses (which the model does not read),
written with pyarrow as ZSTD Parquet with the contract columns of the sidebands table
(format 2: `r` is 0, the designs are fault-free).

It computes each distinct geometry once (numpy over geometries x lines x planets) and repeats
its lines per job, as a careful user would. `--check DIR` compares its rows with a gearsweep
dataset of the same spec (every row, values to 1e-12) instead of timing.

Usage: peer_numpy.py SPEC.toml OUT.parquet [--check DATASET_DIR]
"""

import math
import sys
import time
import tomllib

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

# The preset feki2017-case1 (src/gearbox/presets.rs).
INPUT_HZ = 7.166
ZS1, ZR1, N1 = 21, 150, 3
ZS2, ZR2, N2 = 27, 90, 3
EPS_ALPHA = 1.6
EPS_BETA = 238.82046302623257 * math.sin(math.radians(20.0)) / (math.pi * 20.0)
WINDOW_FACTOR = 1.0
ZERO_PHASING = 1e-9
TOL = 1e-6  # classification tolerances (spacing degrees, phase pitch)


def levels(axis):
    if "values" in axis:
        return list(axis["values"])
    r = axis["range"]
    n = r["steps"]
    if isinstance(r["from"], int) and isinstance(r["to"], int):
        return list(np.linspace(r["from"], r["to"], n).round().astype(int))
    return list(np.linspace(r["from"], r["to"], n))


def sinc(x):
    return np.sinc(x)  # sin(pi x) / (pi x)


def alpha(q, rho):
    """Hann window coefficients (closed form), exact at integer q rho."""
    x = q * rho
    near = np.round(x)
    integer = np.abs(x - near) <= 1e-12 * np.maximum(np.abs(x), 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = 0.5 * rho * sinc(x) / (1.0 - x * x)
    exact = np.where(np.abs(near) == 0, 0.5 * rho, np.where(np.abs(near) == 1, 0.25 * rho, 0.0))
    return np.where(integer, exact, a)


def cis_neg_deg(deg):
    a = np.radians(np.mod(deg, 360.0))
    return np.cos(a) - 1j * np.sin(a)


def group(zr, spacing):
    n = spacing.shape[1]
    equal = np.all(np.abs(spacing - 360.0 / n * np.arange(n)) <= TOL, axis=1)
    gamma = zr[:, None] * spacing / 360.0
    in_phase = np.all(np.abs(gamma - np.round(gamma)) <= TOL, axis=1)
    return np.where(equal, np.where(in_phase, 0, 1), np.where(in_phase, 2, 3))  # A B C D


def lines(zr1, sp1, K, Q, L):
    """Every line of stage 1 and stage 2 for geometries (zr1[g], sp1[g, :]): dict of arrays
    (g, line) in gearsweep's order, with the kept mask."""
    G = len(zr1)
    fc1 = INPUT_HZ * ZS1 / (ZS1 + zr1)
    g9 = math.gcd(ZS2, ZS2 + ZR2)
    p, r = (ZS2 + ZR2) // g9, ZS2 // g9
    f0 = fc1 / p
    sp2 = np.array([0.0, 120.0, 240.0])
    ks, qs, ls = np.arange(1, K + 1), np.arange(-Q, Q + 1), np.arange(-L, L + 1)
    beta = sinc(ks * EPS_ALPHA) * sinc(ks * EPS_BETA)
    out = []
    for stage in (1, 2):
        if stage == 1:
            zr, sp, n, cu = zr1[:, None], sp1, N1, p
            lset, mod_zr, sp_mod = ls, ZR2, np.broadcast_to(sp2, sp1.shape)
            gl = np.where(ls == 0, 1.0, sinc(np.abs(ls) * EPS_ALPHA) * sinc(np.abs(ls) * EPS_BETA))
        else:
            zr, sp, n, cu = np.full((G, 1), ZR2), np.broadcast_to(sp2, (G, N2)), N2, r
            lset, mod_zr, sp_mod = np.array([0]), 0, np.zeros((G, N2))
            gl = np.array([1.0])
        rho = WINDOW_FACTOR / n
        kk, qq, ll = [a.ravel() for a in np.meshgrid(ks, qs, lset, indexing="ij")]
        # Planet tables as gearsweep forms them: (k Zr psi) % 360, q psi, (l Zr2 psi2) % 360.
        tk = cis_neg_deg(np.mod((kk[None, :, None] * zr[:, :, None]) * sp[:, None, :], 360.0))
        tq = cis_neg_deg(qq[None, :, None] * sp[:, None, :])
        tl = cis_neg_deg(np.mod((ll * mod_zr)[None, :, None] * sp_mod[:, None, :], 360.0))
        s = ((tk * tq) * tl).sum(axis=2)  # weights all 1
        # Cancelled by the phasing, or zeroed exactly by the window (q = +-2N, +-3N, ...).
        kept = ((s.real**2 + s.imag**2) > (ZERO_PHASING * n) ** 2) & (alpha(qq, rho) != 0.0)[None, :]
        gline = gl[ll + L] if stage == 1 else np.ones(len(ll))
        c = alpha(qq, rho)[None, :] * beta[kk - 1][None, :] * gline[None, :] * s
        index = (kk[None, :] * zr + qq[None, :]) * cu + (ll * mod_zr * r)[None, :]
        freq = np.abs(index) * f0[:, None]
        phase = np.where(index < 0, -np.angle(c), np.angle(c))
        phase = np.where(phase <= -np.pi, phase + 2 * np.pi, phase)
        out.append(dict(stage=stage, k=kk, q=qq, l=ll, freq=freq, amp=2 * np.abs(c), phase=phase,
                        phasing=np.abs(s) / n, kept=kept,
                        group=group(zr[:, 0], np.ascontiguousarray(sp))))
    return out


def run(spec_path, out_path):
    spec = tomllib.loads(open(spec_path).read())
    rng = spec.get("output", {})
    K, Q, L = rng.get("harmonics", 3), rng.get("sidebands", 6), rng.get("intermod", 3)
    axes = spec["axis"]
    levs = [levels(a) for a in axes]
    shape = [len(v) for v in levs]
    jobs = int(np.prod(shape))
    # Per job: its geometry (ring teeth, spacing); the last axis varies fastest.
    idx = np.indices(shape).reshape(len(shape), -1)
    zr = np.full(jobs, ZR1)
    sp = np.tile(np.array([0.0, 120.0, 240.0]), (jobs, 1))
    for a, ax in enumerate(axes):
        if ax["param"] == "stage1.ring_teeth":
            zr = np.array(levs[a])[idx[a]]
        elif ax["param"] == "stage1.spacing_deg":
            sp = np.array(levs[a], dtype=float)[idx[a]]
        elif not ax["param"].endswith("mesh_stiffness"):
            raise SystemExit(f"peer: axis {ax['param']} is not supported")
    geo = np.concatenate([zr[:, None].astype(float), sp], axis=1)
    uniq, job_geo = np.unique(geo, axis=0, return_inverse=True)
    job_geo = job_geo.ravel()
    schema = pa.schema([
        ("job_id", pa.uint64()), ("model", pa.dictionary(pa.int32(), pa.utf8())),
        ("stage", pa.uint8()), ("group", pa.dictionary(pa.int32(), pa.utf8())),
        ("k", pa.int32()), ("q", pa.int32()), ("l", pa.int32()), ("r", pa.int32()),
        ("freq_hz", pa.float64()),
        ("amplitude", pa.float64()), ("phase_rad", pa.float64()), ("phasing", pa.float64()),
    ])
    groups = pa.array(["A", "B", "C", "D"])
    models = pa.array(["phenomenological", "lumped"])
    writer = pq.ParquetWriter(out_path, schema, compression="zstd")
    batch = 4096  # geometries per numpy pass
    rows = 0
    # Jobs in id order, in blocks whose geometries are computed together.
    block = 20000
    cache = {}
    for j0 in range(0, jobs, block):
        ids = np.arange(j0, min(j0 + block, jobs))
        gs = job_geo[ids]
        need = np.setdiff1d(np.unique(gs), np.fromiter(cache.keys(), dtype=np.int64, count=len(cache)))
        for b0 in range(0, len(need), batch):
            part = need[b0:b0 + batch]
            res = lines(uniq[part, 0].astype(np.int64), uniq[part, 1:], K, Q, L)
            for gi, g in enumerate(part):
                # Per geometry: its kept lines of both stages as 9 columns (stage, group, k, q,
                # l, freq, amplitude, phase, phasing).
                per_stage = []
                for st in res:
                    m = st["kept"][gi]
                    n = int(m.sum())
                    per_stage.append((np.full(n, st["stage"], np.uint8),
                                      np.full(n, st["group"][gi], np.int32),
                                      st["k"][m], st["q"][m], st["l"][m], st["freq"][gi][m],
                                      st["amp"][gi][m], st["phase"][gi][m], st["phasing"][gi][m]))
                cache[g] = [np.concatenate(c) for c in zip(*per_stage)]
        # The block's rows: each job's geometry's lines with its id.
        counts = np.array([len(cache[g][2]) for g in gs])
        if len(np.unique(gs)) == 1:
            stacked = [np.tile(c, len(ids)) for c in cache[gs[0]]]
        else:
            stacked = [np.concatenate([cache[g][i] for g in gs]) for i in range(9)]
        job_id = np.repeat(ids.astype(np.uint64), counts)
        n = len(job_id)
        table = pa.table([
            pa.array(job_id),
            pa.DictionaryArray.from_arrays(pa.array(np.zeros(n, np.int32)), models),
            pa.array(stacked[0]),
            pa.DictionaryArray.from_arrays(pa.array(stacked[1]), groups),
            pa.array(stacked[2].astype(np.int32)), pa.array(stacked[3].astype(np.int32)),
            pa.array(stacked[4].astype(np.int32)), pa.array(np.zeros(n, np.int32)),
            pa.array(stacked[5]), pa.array(stacked[6]),
            pa.array(stacked[7]), pa.array(stacked[8]),
        ], schema=schema)
        writer.write_table(table)
        rows += n
        if len(cache) > 100000:
            cache.clear()
    writer.close()
    return jobs, rows


def check(out_path, dataset):
    import glob
    mine = pq.read_table(out_path).to_pandas()
    theirs = pq.ParquetDataset(sorted(glob.glob(f"{dataset}/sidebands/*.parquet"))).read().to_pandas()
    key = ["job_id", "stage", "k", "q", "l", "r"]
    mine = mine.sort_values(key).reset_index(drop=True)
    theirs = theirs.sort_values(key).reset_index(drop=True)
    assert len(mine) == len(theirs), f"rows: peer {len(mine)}, gearsweep {len(theirs)}"
    for c in key + ["model", "group"]:
        assert (mine[c].astype(str).values == theirs[c].astype(str).values).all(), c
    for c in ["freq_hz", "amplitude", "phasing"]:
        d = np.abs(mine[c].values - theirs[c].values) / np.maximum(np.abs(theirs[c].values), 1.0)
        assert d.max() <= 1e-12, f"{c}: {d.max():.2e}"
    # Phases: compare on the circle, and only where the line is not zero.
    live = theirs["amplitude"].values > 1e-12 * theirs["amplitude"].values.max()
    dp = np.angle(np.exp(1j * (mine["phase_rad"].values - theirs["phase_rad"].values)))[live]
    assert np.abs(dp).max() <= 1e-9, f"phase_rad: {np.abs(dp).max():.2e}"
    print(f"peer check: {len(mine)} rows equal to the gearsweep dataset {dataset}")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    t = time.time()
    jobs, rows = run(sys.argv[1], sys.argv[2])
    dt = time.time() - t
    if "--check" in sys.argv:
        check(sys.argv[2], sys.argv[sys.argv.index("--check") + 1])
    else:
        print(f"numpy+pyarrow peer: {jobs} jobs, {rows} rows in {dt:.2f} s ({rows / dt / 1e6:.2f} M rows/s)")
