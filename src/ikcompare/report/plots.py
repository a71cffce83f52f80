"""Plots of a comparison report, drawn from the results files alone (matplotlib, Agg).

Every function takes rows (typed rows or the results table read from the CSV
files) and the run description,
writes one PNG and returns its file name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ikcompare.models.arrays import FloatArray
from ikcompare.report.summary import probability_cells
from ikcompare.results.map_data import MapData
from ikcompare.results.rows import BranchRow, FamilyRow, IntervalRow, ResultRow, TraceRow
from ikcompare.results.table import Table

DPI = 90
CLASS_COLOURS = {
    "unreachable": "#d9d9d9",
    "limit_blocked": "#fb8072",
    "singular": "#000000",
}
SET_COLOURS = ["#8dd3c7", "#80b1d3", "#bebada", "#fdb462", "#b3de69", "#fccde5"]
BRANCH_COLOURS = {
    "elbow_down": "#1f77b4",
    "elbow_up": "#ff7f0e",
    "straight": "#2ca02c",
    "folded": "#9467bd",
    "forward": "#1f77b4",
    "reverse": "#ff7f0e",
}
#: Colours of the solvers' results on the family plot (none is an elbow's blue or orange).
RESULT_COLOURS = ["#000000", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                  "#bcbd22", "#17becf"]  # fmt: skip
METADATA = {"Software": None}  # no version stamp: identical inputs give identical PNGs


def _categorical(
    ax: plt.Axes,
    xs: Sequence[float],
    ys: Sequence[float],
    keys: Sequence[str],
    colours: dict[str, str],
) -> None:
    """Draw values on a regular grid (given by its points) as an image of categories."""
    xa, ya = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    ux, uy = np.unique(xa), np.unique(ya)
    names = list(colours)
    code = {k: i for i, k in enumerate(names)}
    img = np.full((uy.size, ux.size), -1, dtype=int)
    img[np.searchsorted(uy, ya), np.searchsorted(ux, xa)] = [code[k] for k in keys]
    rgba = np.ones((uy.size, ux.size, 4))
    for n, name in enumerate(names):
        rgba[img == n] = matplotlib.colors.to_rgba(colours[name])
    extent = _cell_extent(ux, uy)
    ax.imshow(rgba, origin="lower", extent=extent, aspect="auto", interpolation="nearest")


def _cell_extent(ux: FloatArray, uy: FloatArray) -> tuple[float, float, float, float]:
    """The (x0, x1, y0, y1) that cells centred on the sorted values ``ux``, ``uy`` cover.

    Half a cell past the first and last centres (a cell 1 wide where there is one value).
    """
    dx = float(ux[-1] - ux[0]) / (ux.size - 1) if ux.size > 1 else 1.0
    dy = float(uy[-1] - uy[0]) / (uy.size - 1) if uy.size > 1 else 1.0
    x0, x1, y0, y1 = float(ux[0]), float(ux[-1]), float(uy[0]), float(uy[-1])
    return x0 - dx / 2, x1 + dx / 2, y0 - dy / 2, y1 + dy / 2


#: Resolution of the map panels: 3.6 in at 75 dpi is 270 pixels for 200 cells.
MAP_DPI = 75


def _save(fig: plt.Figure, out: Path, name: str, tight: bool = True, dpi: int = DPI) -> str:
    # a figure with its own layout is not fitted again (a tight bbox draws it twice)
    box = "tight" if tight and fig.get_layout_engine() is None else None
    fig.savefig(out / name, dpi=dpi, bbox_inches=box, metadata=METADATA)
    plt.close(fig)
    return name


def _legal_key(cls: str, legal: str) -> str:
    if cls != "feasible":
        return cls
    return legal.replace(";", " + ")


def workspace_map(data: MapData | None, out: Path, reach: float) -> str | None:
    """The success map's grid targets coloured by class and by the set of legal branches."""
    if data is None:
        return None
    keys_all = [
        _legal_key(c, lb)
        for c, lb in zip(data.fixed["target_class"], data.fixed["legal_branches"], strict=True)
    ]
    keys = sorted(set(keys_all))
    colours = {}
    extra = iter(SET_COLOURS)
    for k in keys:
        colours[k] = CLASS_COLOURS.get(k) or next(extra, "#cccccc")
    fig, ax = plt.subplots(figsize=(5.5, 5))
    _categorical(ax, data.u.tolist(), data.v.tolist(), keys_all, colours)
    ax.add_patch(plt.Circle((0, 0), reach, fill=False, ls="--", lw=0.8, color="k"))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("target classes and legal branches (closed form)")
    ax.legend(
        handles=[Patch(color=c, label=k) for k, c in colours.items()],
        fontsize=7,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
    )
    return _save(fig, out, "workspace.png")


def _panel_grid(n: int, right: float, pad: float) -> tuple[plt.Figure, Any, float]:
    """A figure of ``n`` map panels, 3 a row, in a fixed layout; its height [in]."""
    cols = min(3, n)
    nrows = math.ceil(n / cols)
    height = 3.4 * nrows + pad
    fig, axes = plt.subplots(nrows, cols, figsize=(3.6 * cols, height), squeeze=False)
    # a fixed layout: laying out 9 panels automatically costs seconds per figure
    fig.subplots_adjust(
        left=0.08, right=right, bottom=0.75 / height, top=1 - 0.85 / height, wspace=0.12,
        hspace=0.3,
    )  # fmt: skip
    return fig, axes, height


def _small_multiples(
    axes: Any, n: int, titles: Sequence[str], extent: tuple[float, ...], labels: tuple[str, str]
) -> None:
    """Panels on one shared frame: the same limits, tick labels on the outer panels only.

    A panel has x ticks where no panel is below it, and y ticks in the first column; the
    others have none (the ticks of 24 axes are most of the time of drawing a map figure).
    """
    cols = axes.shape[1]
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.axis("off")
            continue
        ax.set_title(titles[k], fontsize=9, y=1.0)  # a fixed y: no title-layout pass
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.tick_params(labelsize=7)
        if k + cols < n:
            ax.set_xticks([])
        else:
            ax.set_xlabel(labels[0], fontsize=7)
        if k % cols:
            ax.set_yticks([])
        else:
            ax.set_ylabel(labels[1], fontsize=7)


def _panels(
    data: MapData,
    solvers: Sequence[str],
    colours: dict[str, str],
    labels: tuple[str, str],
) -> tuple[plt.Figure, Any]:
    n = len(solvers)
    fig, axes, _ = _panel_grid(n, right=0.98, pad=0.8)
    u, v = data.u.tolist(), data.v.tolist()
    for ax, s in zip(axes.flat, solvers, strict=False):
        outs = data.outcomes.get(s, [])
        keep = [k for k, o in enumerate(outs) if o]
        if keep:
            _categorical(
                ax, [u[k] for k in keep], [v[k] for k in keep], [outs[k] for k in keep], colours
            )
    extent = _cell_extent(np.unique(np.asarray(data.u)), np.unique(np.asarray(data.v)))
    _small_multiples(axes, n, solvers, extent, labels)
    fig.legend(
        handles=[Patch(color=c, label=k) for k, c in colours.items()],
        loc="lower center",
        ncol=min(len(colours), 5),
        fontsize=8,
        frameon=False,
    )
    return fig, axes


def success_map(data: MapData | None, solvers: Sequence[str], out: Path) -> str | None:
    """Per solver: the outcome on each grid target from the fixed initial guess."""
    if data is None or not solvers:
        return None
    kinds = {
        "success": "#2ca02c",
        "failed (feasible)": "#d62728",
        "outside limits": "#9467bd",
        "infeasible": "#e0e0e0",
    }
    fig, axes = _panels(data, solvers, kinds, ("x [m]", "y [m]"))
    for ax in axes.flat:
        ax.set_aspect("equal")
    fig.suptitle("outcome per grid target, fixed initial guess", fontsize=10)
    return _save(fig, out, "success_map.png", tight=False, dpi=MAP_DPI)


def probability_map(data: MapData | None, solvers: Sequence[str], out: Path) -> str | None:
    """Per solver: the share of random legal starts that succeed on each target cell."""
    if data is None or not solvers:
        return None
    n_cells = int(data.iy.max()) + 1 if data.iy.size else 0
    side = math.isqrt(n_cells)
    k = int(data.ix.max()) + 1 if data.ix.size else 0
    xs = np.asarray(data.u, dtype=float)[::k] if k else np.empty(0)
    ys = np.asarray(data.v, dtype=float)[::k] if k else np.empty(0)
    x0, x1 = (float(xs.min()), float(xs.max())) if xs.size else (0.0, 1.0)
    half = (x1 - x0) / max(1, side - 1) / 2
    extent = (x0 - half, x1 + half, float(ys.min()) - half, float(ys.max()) + half)
    infeasible = np.array([c != "feasible" for c in data.fixed["target_class"][::k]])
    n = len(solvers)
    fig, axes, height = _panel_grid(n, right=0.9, pad=0.9)
    image = None
    for ax, s in zip(axes.flat, solvers, strict=False):
        grid = np.full(n_cells, np.nan)
        cells, runs, hits = probability_cells(data, s)
        grid[cells] = hits / runs
        back = np.where(infeasible, 0.85, 1.0).reshape(side, side)
        ax.imshow(back, origin="lower", extent=extent, cmap="gray", vmin=0, vmax=1,
                  interpolation="nearest", aspect="auto")  # fmt: skip
        image = ax.imshow(grid.reshape(side, side), origin="lower", extent=extent,
                          cmap="RdYlGn", vmin=0.0, vmax=1.0, interpolation="nearest",
                          aspect="auto")  # fmt: skip
    _small_multiples(axes, n, solvers, extent, ("x [m]", "y [m]"))
    if image is not None:
        bar = fig.add_axes((0.92, 0.75 / height, 0.015, 1 - 1.6 / height))
        fig.colorbar(image, cax=bar, label=f"share of {k} random starts that succeed")
    return _save(fig, out, "success_probability.png", tight=False, dpi=MAP_DPI)


def basin_map(
    data: MapData,
    entry: dict[str, Any],
    solvers: Sequence[str],
    out: Path,
    units: tuple[str, str] = ("rad", "rad"),
) -> str | None:
    """One basin target: initial guess grid (q1, q2) → branch reached, per solver."""
    if not solvers:
        return None
    labels = sorted(
        {
            o
            for outs in data.outcomes.values()
            for o in outs
            if o and o not in ("failed", "outside limits")
        }
    )
    colours = {lab: BRANCH_COLOURS.get(lab, "#17becf") for lab in labels}
    colours["failed"] = "#d62728"
    colours["outside limits"] = "#9467bd"
    axis_labels = (f"q1 initial [{units[0]}]", f"q2 initial [{units[1]}]")
    fig, _ = _panels(data, solvers, colours, axis_labels)
    tgt = ", ".join(f"{v:.3f}" for v in entry["target"])
    fig.suptitle(
        f"basin of attraction, target ({tgt}); legal: {entry['legal_branches'] or 'none'}",
        fontsize=10,
    )
    return _save(fig, out, f"basin_{entry['target_id']}.png", tight=False, dpi=MAP_DPI)


def _arm_points(run: dict, q: Sequence[float]) -> tuple[list[float], list[float]]:
    """Joint and tip positions in the 2-D frame (standard planar coordinates)."""
    joints = run["chain"]["joints"]
    signs, offsets = run["plane"]["signs"], run["plane"]["offsets"]
    xs, ys = [0.0], [0.0]
    ang, x, y = 0.0, 0.0, 0.0
    types = [j["type"] for j in joints]
    for i, j in enumerate(joints):
        if j["type"] == "revolute":
            ang += signs[i] * q[i] + offsets[i]
            step = j["length"]
            if i + 1 < len(types) and types[i + 1] == "prismatic":
                step += q[i + 1] + joints[i + 1]["length"]
            x += step * math.cos(ang)
            y += step * math.sin(ang)
            xs.append(x)
            ys.append(y)
    return xs, ys


def arm_drawings(
    branches: Table[BranchRow], rows: Table[ResultRow], run: dict, out: Path
) -> str | None:
    """Each branch of an example target drawn as an arm, with the joint limits."""
    example = run.get("example_target")
    if example is None:
        return None
    sel = [branches.row(int(i)) for i in np.flatnonzero(branches["target_id"] == example)]
    if not sel:
        return None
    n = len(run["chain"]["joints"])
    fig, ax = plt.subplots(figsize=(5.5, 5))
    at = np.flatnonzero(rows["target_id"] == example)
    target = rows.row(int(at[0])) if at.size else None
    handles = []
    for b in sel:
        q = [float(b.q[i]) for i in range(n)]
        xs, ys = _arm_points(run, q)
        colour = BRANCH_COLOURS.get(str(b.label), "#17becf")
        ls = "-" if b.within_limits else ":"
        ax.plot(xs, ys, ls, color=colour, lw=2.5, marker="o", ms=5)
        state = "within limits" if b.within_limits else "outside limits"
        handles.append(Line2D([], [], color=colour, ls=ls, lw=2.5, label=f"{b.label} ({state})"))
        _limit_arcs(ax, run, q, xs, ys, colour)
    if target is not None:
        ax.plot([target.x], [target.y], "k*", ms=12)
        handles.append(Line2D([], [], color="k", marker="*", ls="", ms=10, label="target"))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("exact branches of an example target; wedges: joint ranges", fontsize=9)
    ax.legend(handles=handles, fontsize=7, loc="best")
    return _save(fig, out, "branches.png")


def _limit_arcs(
    ax: plt.Axes,
    run: dict,
    q: Sequence[float],
    xs: Sequence[float],
    ys: Sequence[float],
    colour: str,
) -> None:
    """Draw each revolute joint's legal range as a wedge at the joint."""
    joints = run["chain"]["joints"]
    signs, offsets = run["plane"]["signs"], run["plane"]["offsets"]
    base = 0.0
    k = 0
    scale = 0.12 * sum(j["length"] for j in joints) or 0.1
    for i, j in enumerate(joints):
        if j["type"] != "revolute":
            continue
        lo = signs[i] * j["lower"] + offsets[i] + base
        hi = signs[i] * j["upper"] + offsets[i] + base
        lo, hi = min(lo, hi), max(lo, hi)
        if hi - lo < 2 * math.pi - 1e-9:
            ts = np.linspace(lo, hi, 40)
            px = [xs[k], *(xs[k] + scale * np.cos(ts)), xs[k]]
            py = [ys[k], *(ys[k] + scale * np.sin(ts)), ys[k]]
            ax.fill(px, py, color=colour, alpha=0.12, lw=0)
        base += signs[i] * q[i] + offsets[i]
        k += 1


#: Line styles cycled after the 10 colours, so that no two solvers look alike.
LINE_STYLES = ("-", "--", ":", "-.")


def solver_style(k: int) -> dict[str, Any]:
    """Colour and line style of the k-th solver (distinct for 40 solvers)."""
    return {"color": f"C{k % 10}", "ls": LINE_STYLES[(k // 10) % len(LINE_STYLES)]}


def _outside_legend(ax: Any) -> None:
    """A legend beside the axes, never over the data."""
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)


#: More solvers than this: one small panel per solver instead of overlaid curves.
OVERLAY_MAX = 6


def _histograms(
    values: dict[str, FloatArray],
    bins: Sequence[float],
    xlabel: str,
    out: Path,
    name: str,
    marker: float | None = None,
) -> str:
    """Step histograms per solver: overlaid for a few, small multiples for many.

    Counted by ``numpy.histogram`` and drawn as one ``stairs`` artist per solver
    (a patch per bar costs seconds on a million rows).
    """
    solvers = list(values)
    edges = np.asarray(bins, dtype=np.float64)
    counts = {s: np.histogram(v, bins=edges)[0] for s, v in values.items()}
    if len(solvers) <= OVERLAY_MAX:
        fig, ax = plt.subplots(figsize=(6.5, 3.6))
        for k, s in enumerate(solvers):
            if len(values[s]):
                ax.stairs(counts[s], edges, lw=1.3, label=s, **solver_style(k))
        if marker is not None:
            ax.axvline(marker, color="k", ls="--", lw=0.8)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("runs")
        _outside_legend(ax)
        return _save(fig, out, name)
    cols = 4
    rows = math.ceil(len(solvers) / cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(3.0 * cols, 1.9 * rows + 0.6), sharex=True, squeeze=False
    )
    # x tick labels where no panel is below (a sample solver has fewer runs: own y scale)
    for k, (ax, s) in enumerate(zip(axes.flat, solvers, strict=False)):
        if len(values[s]):
            ax.stairs(counts[s], edges, fill=True, color=solver_style(k)["color"], alpha=0.8)
        if marker is not None:
            ax.axvline(marker, color="k", ls="--", lw=0.8)
        ax.set_title(s, fontsize=8, y=1.0)
        ax.tick_params(labelsize=7, labelbottom=k + cols >= len(solvers))
    for ax in list(axes.flat)[len(solvers) :]:
        ax.axis("off")
    for ax in axes[:, 0]:
        ax.set_ylabel("runs", fontsize=7)
    fig.supxlabel(xlabel, fontsize=8)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.9 / (1.9 * rows + 0.6) + 0.02,
                        top=1 - 0.3 / (1.9 * rows + 0.6), wspace=0.3, hspace=0.6)  # fmt: skip
    return _save(fig, out, name, tight=False)


def distributions(
    rows: Table[ResultRow],
    timings: FloatArray,
    solvers: Sequence[str],
    out: Path,
    success_tol: float = 1e-6,
) -> list[str]:
    """Histograms of the verified error (feasible targets) and of the time per target."""
    main = rows["target_set"] != "grid"
    feasible = main & (rows["target_class"] == "feasible")
    timings = np.asarray(timings, dtype=np.float64)
    solver = rows["solver"]
    errors = {
        s: np.log10(np.maximum(rows["error"][feasible & (solver == s)], 1e-17)) for s in solvers
    }
    e = _histograms(
        errors,
        np.linspace(-17, 1, 37).tolist(),
        "log10 verified error, runs on feasible targets [m, rad]; dashed: tolerance",
        out,
        "errors.png",
        math.log10(success_tol),
    )
    times = {s: np.log10(timings[main & (solver == s) & (timings > 0)]) for s in solvers}
    all_t = np.concatenate(list(times.values())) if times else np.empty(0)
    lo, hi = (float(all_t.min()), float(all_t.max()) + 1e-9) if all_t.size else (0.0, 1.0)
    t = _histograms(
        times,
        np.linspace(lo, hi, 40).tolist(),
        "log10 wall time per target, all runs [µs]",
        out,
        "times.png",
    )
    return [e, t]


def traces(
    trace_rows: Sequence[TraceRow], solvers: Sequence[str], out: Path, success_tol: float
) -> str | None:
    """Convergence traces (verified task error per iteration) on the example targets.

    Solvers whose traces coincide on a target are drawn once, labelled together
    (``dls = qp``), so that no curve hides another.
    """
    if not trace_rows:
        return None
    tids = sorted({int(r.target_id) for r in trace_rows})
    fig, axes = plt.subplots(1, len(tids), figsize=(4.3 * len(tids), 4.6), squeeze=False)
    for ax, tid in zip(axes.flat, tids, strict=True):
        groups: dict[tuple[float, ...], list[int]] = {}
        for k, s in enumerate(solvers):
            ys = tuple(
                round(float(r.error), 14)
                for r in trace_rows
                if r.target_id == tid and r.solver == s
            )
            if ys:
                groups.setdefault(ys, []).append(k)
        for ys, members in groups.items():
            label = " = ".join(solvers[k] for k in members)
            ax.semilogy(
                range(len(ys)), [max(v, 1e-17) for v in ys], marker=".", ms=3, lw=1,
                label=label, **solver_style(members[0]),
            )  # fmt: skip
        ax.axhline(success_tol, color="k", ls="--", lw=0.8)
        ax.set_title(f"target {tid}", fontsize=9)
        ax.set_xlabel("iteration (restarts continue the count)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False)
    axes.flat[0].set_ylabel("task error [m, rad]")
    return _save(fig, out, "traces.png")


def family_plot(
    family: Sequence[FamilyRow],
    intervals: Sequence[IntervalRow],
    rows: Table[ResultRow],
    solvers: Sequence[str],
    out: Path,
) -> list[str]:
    """RRR position targets: joint angles against φ for both elbows, legal arcs, solver results."""
    names = []
    markers = ["o", "s", "^", "v", "D", "P", "X", "*", "h"]
    for tid in sorted({int(r.target_id) for r in family}):
        fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
        for elbow, colour in (("elbow_down", "#1f77b4"), ("elbow_up", "#ff7f0e")):
            pts = [r for r in family if r.target_id == tid and r.elbow == elbow]
            phi = np.array([float(r.phi) for r in pts])
            legal = np.array([bool(r.legal) for r in pts])
            for j, ax in enumerate(axes):
                q = np.array([float(r.q[j]) for r in pts])
                ax.plot(phi, q, ".", color=colour, ms=1.5, alpha=0.35)
                ax.plot(
                    phi[legal],
                    q[legal],
                    ".",
                    color=colour,
                    ms=3.5,
                    label=f"{elbow} (bold: within limits)" if j == 0 else None,
                )
        for iv in intervals:
            if iv.target_id == tid and iv.kind == "legal":
                colour = "#1f77b4" if iv.elbow == "elbow_down" else "#ff7f0e"
                lo, hi = float(iv.lo), float(iv.hi)
                # an interval may extend past ±π: shade its wrapped pieces
                for a, b in _wrapped_spans(lo, hi):
                    for ax in axes:
                        ax.axvspan(a, b, color=colour, alpha=0.07)
        res = (rows["target_id"] == tid) & rows["converged"]
        for k, s in enumerate(solvers):
            sel = res & (rows["solver"] == s)
            for j, ax in enumerate(axes):
                ax.scatter(
                    [_wrap(p) for p in rows["phi"][sel].tolist()],
                    rows["q"][sel, j],
                    marker=markers[k % len(markers)],
                    s=30,
                    facecolors="none",
                    edgecolors=RESULT_COLOURS[k % len(RESULT_COLOURS)],
                    linewidths=1.0,
                    label=s if j == 0 else None,
                )
        for j, ax in enumerate(axes):
            ax.set_ylabel(f"q{j + 1} [rad]")
        axes[-1].set_xlabel("end-effector angle φ [rad]")
        axes[0].legend(fontsize=6, ncol=2, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        at = np.flatnonzero(rows["target_id"] == tid)
        where = f" (x = {rows['x'][at[0]]:.4g} m, y = {rows['y'][at[0]]:.4g} m)" if at.size else ""
        axes[0].set_title(
            f"self-motion family of target {tid}{where}; markers: converged solver results",
            fontsize=9,
        )
        names.append(_save(fig, out, f"family_{tid}.png"))
    return names


def _wrapped_spans(lo: float, hi: float) -> list[tuple[float, float]]:
    """[lo, hi] cut into pieces inside [-π, π]."""
    shift = 2 * math.pi * math.floor((lo + math.pi) / (2 * math.pi))
    lo, hi = lo - shift, hi - shift
    if hi <= math.pi:
        return [(lo, hi)]
    return [(lo, math.pi), (-math.pi, min(hi - 2 * math.pi, math.pi))]


def _wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)
