"""Plots of a comparison report, drawn from the results files alone (matplotlib, Agg).

Every function takes rows (dicts from the CSV files) and the run description,
writes one PNG and returns its file name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ikcompare.results.rows import BranchRow, FamilyRow, IntervalRow, ResultRow, TraceRow

Row = ResultRow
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
METADATA = {"Software": None}  # no version stamp: identical inputs give identical PNGs


def _categorical(
    ax: plt.Axes,
    xs: Sequence[float],
    ys: Sequence[float],
    keys: Sequence[str],
    colours: dict[str, str],
) -> None:
    """Draw values on a regular grid (given by its points) as an image of categories."""
    ux, uy = sorted(set(xs)), sorted(set(ys))
    ix = {v: i for i, v in enumerate(ux)}
    iy = {v: i for i, v in enumerate(uy)}
    names = list(colours)
    img = np.full((len(uy), len(ux)), -1, dtype=int)
    for x, y, k in zip(xs, ys, keys, strict=True):
        img[iy[y], ix[x]] = names.index(k)
    rgba = np.ones((len(uy), len(ux), 4))
    for n, name in enumerate(names):
        rgba[img == n] = matplotlib.colors.to_rgba(colours[name])
    dx = (ux[-1] - ux[0]) / max(1, len(ux) - 1) if len(ux) > 1 else 1.0
    dy = (uy[-1] - uy[0]) / max(1, len(uy) - 1) if len(uy) > 1 else 1.0
    extent = (ux[0] - dx / 2, ux[-1] + dx / 2, uy[0] - dy / 2, uy[-1] + dy / 2)
    ax.imshow(rgba, origin="lower", extent=extent, aspect="auto", interpolation="nearest")


def _save(fig: plt.Figure, out: Path, name: str) -> str:
    fig.savefig(out / name, dpi=DPI, bbox_inches="tight", metadata=METADATA)
    plt.close(fig)
    return name


def _grid_rows(rows: Sequence[Row], solver: str) -> list[Row]:
    return [r for r in rows if r.target_set == "grid" and r.solver == solver]


def _legal_key(r: Row) -> str:
    if r.target_class != "feasible":
        return str(r.target_class)
    return str(r.legal_branches).replace(";", " + ")


def workspace_map(
    rows: Sequence[Row], solvers: Sequence[str], out: Path, reach: float
) -> str | None:
    """Grid targets coloured by class and by the set of legal branches."""
    grid = _grid_rows(rows, solvers[0])
    if not grid:
        return None
    keys = sorted({_legal_key(r) for r in grid})
    colours = {}
    extra = iter(SET_COLOURS)
    for k in keys:
        colours[k] = CLASS_COLOURS.get(k) or next(extra, "#cccccc")
    fig, ax = plt.subplots(figsize=(5.5, 5))
    _categorical(
        ax,
        [float(r.x) for r in grid],
        [float(r.y) for r in grid],
        [_legal_key(r) for r in grid],
        colours,
    )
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


def success_map(rows: Sequence[Row], solvers: Sequence[str], out: Path) -> str | None:
    """Per solver: success on grid targets from the fixed initial guess."""
    if not _grid_rows(rows, solvers[0]):
        return None
    n = len(solvers)
    cols = min(3, n)
    nrows = math.ceil(n / cols)
    fig, axes = plt.subplots(
        nrows, cols, figsize=(3.6 * cols, 3.4 * nrows), squeeze=False, layout="constrained"
    )
    kinds = {
        "success": "#2ca02c",
        "failed (feasible)": "#d62728",
        "outside limits": "#9467bd",
        "infeasible": "#e0e0e0",
    }
    for ax, s in zip(axes.flat, solvers, strict=False):
        grid = _grid_rows(rows, s)
        _categorical(
            ax,
            [float(r.x) for r in grid],
            [float(r.y) for r in grid],
            [_grid_kind(r) for r in grid],
            kinds,
        )
        ax.set_aspect("equal")
        ax.set_title(s, fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.legend(
        handles=[Patch(color=c, label=k) for k, c in kinds.items()],
        loc="outside lower center",
        ncol=4,
        fontsize=8,
    )
    fig.suptitle("success per grid target, fixed initial guess", fontsize=10)
    return _save(fig, out, "success_map.png")


def _grid_kind(r: Row) -> str:
    if r.target_class != "feasible":
        return "outside limits" if not r.within_limits else "infeasible"
    if r.success:
        return "success"
    if not r.within_limits:
        return "outside limits"
    return "failed (feasible)"


def basin_maps(basins: Sequence[Row], solvers: Sequence[str], out: Path, run: dict) -> list[str]:
    """Per basin target: initial guess grid (q1, q2) → branch reached, per solver."""
    names = []
    for tid in sorted({int(r.target_id) for r in basins}):
        sel = [r for r in basins if r.target_id == tid]
        n = len(solvers)
        cols = min(3, n)
        nrows = math.ceil(n / cols)
        fig, axes = plt.subplots(
            nrows, cols, figsize=(3.6 * cols, 3.4 * nrows), squeeze=False, layout="constrained"
        )
        labels = sorted({str(r.branch) for r in sel if r.success and r.branch})
        colours = {lab: BRANCH_COLOURS.get(lab, "#17becf") for lab in labels}
        colours["failed"] = "#d62728"
        colours["outside limits"] = "#9467bd"
        first = sel[0]
        for ax, s in zip(axes.flat, solvers, strict=False):
            rs = [r for r in sel if r.solver == s]
            if rs:
                _categorical(
                    ax,
                    [float(r.q0[0]) for r in rs],
                    [float(r.q0[1]) for r in rs],
                    [_basin_key(r) for r in rs],
                    colours,
                )
            ax.set_title(s, fontsize=9)
            ax.set_xlabel("q1 initial [rad]", fontsize=7)
            ax.set_ylabel("q2 initial", fontsize=7)
            ax.tick_params(labelsize=7)
        for ax in list(axes.flat)[n:]:
            ax.axis("off")
        fig.legend(
            handles=[Patch(color=c, label=k) for k, c in colours.items()],
            loc="outside lower center",
            ncol=len(colours),
            fontsize=8,
        )
        tgt = f"{first.x:.3f}, {first.y:.3f}"
        if first.phi_target is not None:
            tgt += f", {first.phi_target:.3f}"
        fig.suptitle(
            f"basin of attraction, target ({tgt}); legal: {first.legal_branches or 'none'}",
            fontsize=10,
        )
        names.append(_save(fig, out, f"basin_{tid}.png"))
    return names


def _basin_key(r: Row) -> str:
    if r.success:
        return str(r.branch)
    if r.converged and not r.within_limits:
        return "outside limits"
    return "failed"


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
    branches: Sequence[BranchRow], rows: Sequence[Row], run: dict, out: Path
) -> str | None:
    """Each branch of an example target drawn as an arm, with the joint limits."""
    example = run.get("example_target")
    if example is None:
        return None
    sel = [b for b in branches if b.target_id == example]
    if not sel:
        return None
    n = len(run["chain"]["joints"])
    fig, ax = plt.subplots(figsize=(5.5, 5))
    target = next((r for r in rows if r.target_id == example), None)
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


def distributions(
    rows: Sequence[Row], timings: Sequence[float], solvers: Sequence[str], out: Path
) -> list[str]:
    """Histograms of the verified error (feasible targets) and of the time per solve."""
    main = [(r, t) for r, t in zip(rows, timings, strict=True) if r.target_set != "grid"]
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    bins = np.linspace(-17, 1, 37)
    for s in solvers:
        errs = [
            max(float(r.error), 1e-17)
            for r, _ in main
            if r.solver == s and r.target_class == "feasible"
        ]
        if errs:
            ax.hist(np.log10(errs), bins=list(bins), histtype="step", lw=1.5, label=s)
    ax.axvline(-6, color="k", ls="--", lw=0.8)
    ax.set_xlabel("log10 verified error (feasible targets) [m, rad]; dashed: tolerance")
    ax.set_ylabel("runs")
    ax.legend(fontsize=7)
    e = _save(fig, out, "errors.png")
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    all_t = [t for _, t in main if t > 0]
    if all_t:
        bins = np.linspace(math.log10(min(all_t)), math.log10(max(all_t)) + 1e-9, 40)
        for s in solvers:
            ts = [t for r, t in main if r.solver == s and t > 0]
            if ts:
                ax.hist(np.log10(ts), bins=list(bins), histtype="step", lw=1.5, label=s)
    ax.set_xlabel("log10 wall time per solve [µs]")
    ax.set_ylabel("runs")
    ax.legend(fontsize=7)
    t = _save(fig, out, "times.png")
    return [e, t]


def traces(
    trace_rows: Sequence[TraceRow], solvers: Sequence[str], out: Path, success_tol: float
) -> str | None:
    """Convergence traces (verified task error per iteration) on the example targets."""
    if not trace_rows:
        return None
    tids = sorted({int(r.target_id) for r in trace_rows})
    fig, axes = plt.subplots(1, len(tids), figsize=(4 * len(tids), 3.4), squeeze=False)
    for ax, tid in zip(axes.flat, tids, strict=True):
        for s in solvers:
            pts = [(r.step, r.error) for r in trace_rows if r.target_id == tid and r.solver == s]
            if pts:
                xs, ys = zip(*pts, strict=True)
                ax.semilogy(xs, [max(float(v), 1e-17) for v in ys], marker=".", ms=3, lw=1, label=s)
        ax.axhline(success_tol, color="k", ls="--", lw=0.8)
        ax.set_title(f"target {tid}", fontsize=9)
        ax.set_xlabel("iteration (restarts continue the count)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes.flat[0].set_ylabel("task error [m, rad]")
    axes.flat[0].legend(fontsize=7)
    return _save(fig, out, "traces.png")


def family_plot(
    family: Sequence[FamilyRow],
    intervals: Sequence[IntervalRow],
    rows: Sequence[Row],
    solvers: Sequence[str],
    out: Path,
) -> list[str]:
    """RRR position targets: joint angles against φ for both elbows, legal arcs, solver results."""
    names = []
    markers = ["o", "s", "^", "v", "D", "P", "X"]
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
        res = [r for r in rows if r.target_id == tid and r.converged]
        for k, s in enumerate(solvers):
            sel = [r for r in res if r.solver == s]
            for j, ax in enumerate(axes):
                ax.scatter(
                    [_wrap(float(r.phi)) for r in sel],
                    [float(r.q[j]) for r in sel],
                    marker=markers[k % len(markers)],
                    s=28,
                    facecolors="none",
                    edgecolors="k",
                    linewidths=0.8,
                    label=s if j == 0 else None,
                )
        for j, ax in enumerate(axes):
            ax.set_ylabel(f"q{j + 1} [rad]")
        axes[-1].set_xlabel("end-effector angle φ [rad]")
        axes[0].legend(fontsize=6, ncol=2, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        axes[0].set_title(
            f"self-motion family of target {tid}; black: converged solver results", fontsize=9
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
