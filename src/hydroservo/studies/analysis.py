"""Query and plot study results: DuckDB SQL over the Parquet dataset; tornado,
scatter matrix and histograms with percentiles (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hydroservo.errors import InputError
from hydroservo.studies.store import part_files, read_metadata, read_table


def query(results: str | Path, sql: str) -> tuple[list[str], list[tuple]]:
    """Run ``sql`` with the results available as the table ``results`` (DuckDB, in memory, with
    external access switched off and the configuration locked: a query reads only the results)."""
    import duckdb

    files = part_files(results)
    if not files:
        raise InputError("results", str(results), "holds no study results (no part-*.parquet files)")
    con = duckdb.connect(":memory:")
    try:
        lst = ", ".join("'" + str(f).replace("'", "''") + "'" for f in files)
        con.execute(f"CREATE TABLE results AS SELECT * FROM read_parquet([{lst}], union_by_name=true)")
        # the user's SQL sees the results and nothing else: no file read or written (COPY ... TO,
        # read_csv(...), ATTACH), no extension loaded, and no setting changed back
        con.execute("SET enable_external_access = false")
        con.execute("SET lock_configuration = true")
        cur = con.execute(sql)
        cols = [d[0] for d in cur.description] if cur.description else []
        return cols, cur.fetchall()
    except duckdb.Error as exc:
        raise InputError("SQL", sql, f"failed in DuckDB: {exc}") from None
    finally:
        con.close()


def percentiles(values, q=(5, 50, 95)) -> dict[str, float]:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    return {f"p{p:g}": float(np.percentile(v, p)) for p in q} if v.size else {}


def tornado_data(inputs: dict[str, np.ndarray], y: np.ndarray) -> dict[str, float]:
    """Output swing per input: the linear-regression coefficient on standardised
    inputs times the input's 5-95 % range (ordinary least squares over all points)."""
    names = list(inputs)
    X = np.column_stack([inputs[n] for n in names])
    ok = np.all(np.isfinite(X), axis=1) & np.isfinite(y)
    X, y = X[ok], y[ok]
    if len(y) < len(names) + 2:
        return {}
    lo, hi = np.percentile(X, 5, axis=0), np.percentile(X, 95, axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    A = np.column_stack([np.ones(len(y)), (X - lo) / span])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    return {n: float(c) for n, c in zip(names, coef[1:])}


def plot(results: str | Path, out_dir: str | Path) -> list[str]:
    """Histograms (with 5/50/95 % percentiles), scatter matrix and tornado charts; returns the PNG paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    meta = read_metadata(results)
    if meta is None:
        raise InputError("results", str(results), "holds no study results")
    t = read_table(results).to_pandas()
    t = t[t["status"] == "ok"]
    if t.empty:
        raise InputError("results", str(results), "has no successful points to plot")
    ins, outs = list(meta["inputs"]), [o for o in meta["outputs"] if t[o].notna().any()]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    n = len(outs)
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 2.8), squeeze=False)
    for ax, o in zip(axes[0], outs):
        v = t[o].dropna().to_numpy(float)
        ax.hist(v, bins=min(30, max(5, len(v) // 3)), color="#4477aa")
        for k, p in percentiles(v).items():
            ax.axvline(p, color="k", ls="--", lw=0.8)
            ax.text(p, ax.get_ylim()[1] * 0.95, k, rotation=90, va="top", fontsize=7)
        ax.set_title(f"{o} [{meta['outputs'][o] or '-'}]", fontsize=8)
    fig.tight_layout()
    files.append(str(out / "histograms.png"))
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    cols = ins + outs
    k = len(cols)
    fig, axes = plt.subplots(k, k, figsize=(1.8 * k, 1.8 * k), squeeze=False)
    for i, a in enumerate(cols):
        for j, b in enumerate(cols):
            ax = axes[i][j]
            if i == j:
                ax.hist(t[a].dropna(), bins=20, color="#999999")
            else:
                ax.scatter(t[b], t[a], s=4)
            ax.tick_params(labelsize=5)
            if j == 0:
                ax.set_ylabel(a, fontsize=6)
            if i == k - 1:
                ax.set_xlabel(b, fontsize=6)
    fig.tight_layout()
    files.append(str(out / "scatter-matrix.png"))
    fig.savefig(files[-1], dpi=100)
    plt.close(fig)
    X = {n_: t[n_].to_numpy(float) for n_ in ins}
    fig, axes = plt.subplots(1, n, figsize=(3.5 * n, 0.5 + 0.4 * len(ins)), squeeze=False)
    for ax, o in zip(axes[0], outs):
        sw = tornado_data(X, t[o].to_numpy(float))
        order = sorted(sw, key=lambda s: abs(sw[s]))
        ax.barh(order, [sw[s] for s in order], color=["#cc6677" if sw[s] < 0 else "#117733" for s in order])
        ax.set_title(f"{o}: swing over 5-95 % of inputs", fontsize=8)
        ax.tick_params(labelsize=6)
    fig.tight_layout()
    files.append(str(out / "tornado.png"))
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    return files
