#!/usr/bin/env python3
"""Load a gearsweep result dataset in pandas and in polars and print a pivot:
the stage-1 mesh-line amplitude (k = 1, q = 0, l = 0) by stage-1 group.

    python scripts/examples/load_results.py out/feki2017
"""
import sys

import pandas as pd
import polars as pl


def main(dataset: str) -> None:
    # pandas: a directory of parts is one table; dictionary columns arrive as category.
    sidebands = pd.read_parquet(f"{dataset}/sidebands")
    jobs = pd.read_parquet(f"{dataset}/jobs")
    print(f"pandas: {len(jobs)} jobs, {len(sidebands)} lines")
    print(jobs["status"].value_counts().to_string())
    mesh = sidebands.query("stage == 1 and k == 1 and q == 0 and l == 0")
    print("\nstage-1 mesh line (k=1, q=0, l=0), pandas pivot:")
    print(
        mesh.pivot_table(index="group", columns="model", values="amplitude",
                         aggfunc=["count", "mean"], observed=True).to_string()
    )

    # polars: glob the parts; dictionary columns arrive as Categorical.
    sb = pl.read_parquet(f"{dataset}/sidebands/*.parquet")
    pivot = (
        sb.filter((pl.col("stage") == 1) & (pl.col("q") == 0) & (pl.col("l") == 0))
        .group_by(["group", "k"])
        .agg(pl.col("amplitude").mean().alias("mean_amplitude"), pl.len().alias("lines"))
        .sort(["group", "k"])
    )
    print("\nstage-1 mesh harmonics (q=0, l=0) by group, polars:")
    print(pivot)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
