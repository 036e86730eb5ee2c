"""The chosen metrics of a sweep over its axes, one PNG: a row of panels per metric.

With two axes (x, y) each panel is a heatmap of the metric over the x and y values, a column of panels per
value of the facet axis, one colour scale per row; an axis drawn at random gives a scatter plot coloured by
the metric instead. With one axis (x) each panel has the metric against x, a line per facet value. Failed
runs show as "failed" cells (no points); undefined values (NaN) as "-".
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure


def _order(values):
    """Distinct values, sorted (None, a run not setting the axis, first)."""
    return sorted(set(values), key=lambda v: (v is not None, v if v is not None else 0))


def _label(value):
    return "-" if value is None else f"{value:g}" if isinstance(value, float) else str(value)


def _finite(values):
    return [v for v in values if v is not None and math.isfinite(v)]


def plot(results, settings, path, sampled=(), title=""):
    """Draw ``settings`` (``{"metrics": [...], "x", "y", "facet"}``, the sweep's plot) from the results table
    into ``path``; ``sampled``: the axes drawn at random. Returns ``path``."""
    rows = results.to_pylist()
    names, x, y, facet = settings["metrics"], settings["x"], settings["y"], settings["facet"]
    facets = _order(r[facet] for r in rows) if facet else [None]
    heat = y is not None
    ncols = len(facets) if heat else 1
    fig = Figure(figsize=(0.4 + 3.4 * ncols, 0.6 + 2.6 * len(names)), layout="constrained")
    axes = fig.subplots(len(names), ncols, squeeze=False)
    for row, name in zip(axes, names, strict=True):
        values = [r[name] for r in rows]
        finite = _finite(values)
        scale = (min(finite), max(finite)) if finite else (0.0, 1.0)
        if heat:
            image = None
            for ax, value in zip(row, facets, strict=True):
                subset = [r for r in rows if not facet or r[facet] == value]
                image = (_scatter if x in sampled or y in sampled else _heatmap)(ax, subset, rows, name, x, y, scale)
                ax.set_title(f"{facet} = {_label(value)}" if facet else name, fontsize=9)
            fig.colorbar(image, ax=list(row), label=f"{name}", shrink=0.9)
        else:
            _lines(row[0], rows, name, x, facet, facets)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=90)
    return path


def _heatmap(ax, subset, rows, name, x, y, scale):
    xs, ys = _order(r[x] for r in rows), _order(r[y] for r in rows)
    largest = max(abs(scale[0]), abs(scale[1]))
    decimals = max(0, 2 - math.floor(math.log10(largest))) if largest > 0 else 0  # 3 digits of the largest
    grid = np.full((len(ys), len(xs)), np.nan)
    text = {}
    for r in subset:
        i, j = ys.index(r[y]), xs.index(r[x])
        value = r[name]
        if r["status"] != "ok":
            text[i, j] = "failed"
        elif value is None or not math.isfinite(value):
            text[i, j] = "-"
        else:
            grid[i, j] = value
            text[i, j] = f"{value:.{decimals}f}"
    ax.set_facecolor("0.85")
    image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis", vmin=scale[0], vmax=scale[1])
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs], fontsize=7, rotation=45 if len(xs) > 6 else 0)
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys], fontsize=7)
    ax.set_xlabel(x, fontsize=8)
    ax.set_ylabel(y, fontsize=8)
    if len(xs) * len(ys) <= 100:
        middle = (scale[0] + scale[1]) / 2
        for (i, j), label in text.items():
            dark = math.isfinite(grid[i, j]) and grid[i, j] < middle
            ax.text(j, i, label, ha="center", va="center", fontsize=6, color="white" if dark else "black")
    return image


def _scatter(ax, subset, rows, name, x, y, scale):
    ok = [r for r in subset if r["status"] == "ok" and r[name] is not None and math.isfinite(r[name])]
    image = ax.scatter([r[x] for r in ok], [r[y] for r in ok], c=[r[name] for r in ok], cmap="viridis",
                       vmin=scale[0], vmax=scale[1], s=18)
    bad = [r for r in subset if r not in ok]
    ax.scatter([r[x] for r in bad], [r[y] for r in bad], marker="x", color="0.5", s=18)
    ax.set_xlabel(x, fontsize=8)
    ax.set_ylabel(y, fontsize=8)
    return image


def _lines(ax, rows, name, x, facet, facets):
    xs = _order(r[x] for r in rows)
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs)
    for value in facets:
        points = sorted(((xs.index(r[x]) if not numeric else r[x], r[name]) for r in rows
                         if (not facet or r[facet] == value) and r["status"] == "ok" and r[name] is not None),
                        key=lambda p: p[0])
        ax.plot([p[0] for p in points], [p[1] for p in points], "o-", ms=3,
                label=f"{facet} = {_label(value)}" if facet else None)
    if numeric and xs[0] > 0 and xs[-1] / xs[0] >= 100:
        ax.set_xscale("log")
    if not numeric:
        ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
    ax.set_xlabel(x, fontsize=8)
    ax.set_ylabel(name, fontsize=8)
    ax.grid(alpha=0.3)
    if facet:
        ax.legend(fontsize=7)
