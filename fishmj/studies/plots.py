"""Figures of the studies (matplotlib, Agg): annotated score heatmaps, performance profiles and
one-sweep score plots."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fishmj.files import atomic_path


def _pyplot():
    """matplotlib's pyplot on the file-only Agg backend, imported where a figure is drawn (not
    by every ``fishmj`` command that imports the studies)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@dataclass
class Panel:
    """One heatmap: ``values`` (rows, cols) with labels; NaN cells are left blank."""

    title: str
    values: np.ndarray
    rows: list[str]
    cols: list[str]
    xlabel: str = ""
    ylabel: str = ""


def save_heatmaps(
    path: Path, panels: list[Panel], ncols: int, label: str = "score (0-1000)", vmax: float = 1000.0
) -> Path:
    """Panels on one grid of ``ncols`` columns, one shared 0-``vmax`` colour scale, as a PNG."""
    nrows = -(-len(panels) // ncols)
    label_w = 0.07 * max(len(r) for p in panels for r in p.rows)
    cell_w = max(max(len(p.cols) for p in panels) * 0.8, 2.0)
    cell_h = max(max(len(p.rows) for p in panels) * 0.32, 1.8)
    plt = _pyplot()
    fig, axes = plt.subplots(
        nrows,
        ncols,
        squeeze=False,
        layout="constrained",
        figsize=(ncols * cell_w + label_w + 1.5, nrows * (cell_h + 0.8)),
    )
    image = None
    for k, (ax, p) in enumerate(zip(axes.flat, panels)):
        image = ax.imshow(
            np.ma.masked_invalid(p.values), cmap="viridis", vmin=0, vmax=vmax, aspect="auto"
        )
        long = max(len(c) for c in p.cols) > 4
        ax.set_xticks(
            range(len(p.cols)),
            p.cols,
            rotation=30 if long else 0,
            ha="right" if long else "center",
            fontsize=8,
        )
        shared = k % ncols and p.rows == panels[k - k % ncols].rows  # labels on the row's left
        ax.set_yticks(range(len(p.rows)), [] if shared else p.rows, fontsize=8)
        ax.set(title=p.title, xlabel=p.xlabel, ylabel="" if shared else p.ylabel)
        for (i, j), v in np.ndenumerate(p.values):
            if np.isfinite(v):
                ax.text(
                    j,
                    i,
                    f"{v:.0f}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if v < 0.6 * vmax else "black",
                )
    for ax in axes.flat[len(panels) :]:
        ax.axis("off")
    if image is not None:
        fig.colorbar(image, ax=axes, label=label, shrink=0.8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def save_profiles(path: Path, taus: np.ndarray, curves: dict[str, tuple]) -> Path:
    """Performance profiles: per name a (fraction, lo, hi) triple over ``taus``, as a PNG."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, (frac, lo, hi) in curves.items():
        (line,) = ax.plot(taus, frac, label=name)
        ax.fill_between(taus, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set(
        xlabel=r"normalised score $\tau$",
        ylabel=r"fraction of runs with score > $\tau$",
        ylim=(0, 1.02),
        xlim=(taus[0], taus[-1]),
        title="performance profiles (95% CI)",
    )
    ax.grid(alpha=0.3)
    ax.legend()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def save_sweep(
    path: Path, title: str, labels: list[str], curves: dict[str, tuple], label: str = "score"
) -> Path:
    """One sweep's conditions along x, per name a (mean, lo, hi) triple of arrays drawn as
    markers with interval bars (NaN: not drawn), names side by side, as a PNG."""
    x = np.arange(len(labels), dtype=float)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(max(5.0, 0.6 * len(labels) + 3.0), 3.8), layout="constrained")
    step = 0.6 / max(len(curves), 1)
    for k, (name, (mean, lo, hi)) in enumerate(curves.items()):
        mean, lo, hi = (np.asarray(a, dtype=float) for a in (mean, lo, hi))
        err = np.nan_to_num(np.vstack([mean - lo, hi - mean]))
        offset = (k - (len(curves) - 1) / 2) * step
        ax.errorbar(x + offset, mean, yerr=err, marker="o", ms=4, lw=1, capsize=2, label=name)
    long = max(len(s) for s in labels) > 6
    ax.set_xticks(x, labels, rotation=30 if long else 0, ha="right" if long else "center")
    ax.tick_params(axis="x", labelsize=8)
    ax.set(title=title, ylabel=label)
    ax.grid(axis="y", alpha=0.3)
    fig.legend(loc="outside lower center", ncols=min(len(curves), 3), fontsize=8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)  # the constrained layout fits it: no tight-bbox pass
    plt.close(fig)
    return path
