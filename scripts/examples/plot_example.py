#!/usr/bin/env python3
"""Custom figures from a gearsweep dataset with polars + matplotlib.

    python scripts/examples/plot_example.py out/feki2017 figures/

Writes two PNG files into the output directory:
- spectrum-job0.png: the lines of job 0, one stem colour per stage, every model in the data
  (the built-in `gearsweep plot spectrum --dataset DIR --job 0` draws the same lines);
- mesh-line-by-group.png: the stage-1 mesh line (k=1, q=0, l=0) of every finished job against
  the stage-1 mesh frequency, coloured by the stage-1 group A/B/C/D.
Prints the paths and the number of points drawn; exits non-zero if a figure is empty.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import polars as pl  # noqa: E402

STAGE_COLOURS = {1: "#1f77b4", 2: "#d62728"}
GROUP_COLOURS = {"A": "#1b9e77", "B": "#d95f02", "C": "#7570b3", "D": "#e7298a"}


def main(dataset: str, out_dir: str) -> None:
    os.makedirs(out_dir, exist_ok=True)
    sb = pl.read_parquet(f"{dataset}/sidebands/*.parquet")
    jobs = pl.read_parquet(f"{dataset}/jobs/*.parquet")

    # 1. the spectrum of job 0, each model normalised to its strongest line
    job = sb.filter(pl.col("job_id") == 0)
    models = sorted(job["model"].cast(pl.Utf8).unique().to_list())
    if job.is_empty():
        sys.exit("job 0 has no lines")
    fig, axes = plt.subplots(len(models), 1, figsize=(11, 3.2 * len(models)), squeeze=False)
    for ax, model in zip(axes[:, 0], models):
        lines = job.filter(pl.col("model").cast(pl.Utf8) == model)
        peak = lines["amplitude"].max()
        for stage, colour in STAGE_COLOURS.items():
            s = lines.filter((pl.col("stage") == stage) & (pl.col("amplitude") >= 1e-3 * peak))
            if s.is_empty():
                continue
            ax.vlines(s["freq_hz"], 0, s["amplitude"] / peak, colors=colour, label=f"stage {stage}")
        ax.set_title(f"job 0, {model}")
        ax.set_ylabel("relative amplitude")
        ax.legend()
    axes[-1, 0].set_xlabel("frequency, Hz")
    fig.tight_layout()
    path1 = os.path.join(out_dir, "spectrum-job0.png")
    fig.savefig(path1, dpi=90)
    plt.close(fig)

    # 2. the stage-1 mesh line of every finished job, by group
    mesh = (
        sb.filter((pl.col("stage") == 1) & (pl.col("k") == 1) & (pl.col("q") == 0)
                  & (pl.col("l") == 0) & (pl.col("model").cast(pl.Utf8) == "phenomenological"))
        .select(["job_id", "amplitude"])
    )
    ok = jobs.filter(pl.col("status").cast(pl.Utf8) == "ok").select(
        ["job_id", "stage1_mesh_hz", pl.col("stage1_group").cast(pl.Utf8)]
    )
    # a finished job without the row: the phasing cancelled the line (amplitude 0)
    points = ok.join(mesh, on="job_id", how="left").with_columns(pl.col("amplitude").fill_null(0.0))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for group, colour in GROUP_COLOURS.items():
        g = points.filter(pl.col("stage1_group") == group)
        if not g.is_empty():
            ax.scatter(g["stage1_mesh_hz"], g["amplitude"], s=18, color=colour, label=f"group {group}")
    ax.set_xlabel("stage-1 mesh frequency, Hz")
    ax.set_ylabel("stage-1 mesh line amplitude")
    ax.legend()
    fig.tight_layout()
    path2 = os.path.join(out_dir, "mesh-line-by-group.png")
    fig.savefig(path2, dpi=90)
    plt.close(fig)

    if points.is_empty():
        sys.exit("no finished job to draw")
    print(f"{path1}: {len(job)} lines of job 0 ({', '.join(models)})")
    print(f"{path2}: {len(points)} jobs")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
