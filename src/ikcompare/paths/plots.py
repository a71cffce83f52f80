"""Pictures of a path report: the path per solver coloured by branch, joint trajectories."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from ikcompare.report.plots import BRANCH_COLOURS, METADATA, solver_style

DPI = 80


def _colour(branch: str) -> str:
    return BRANCH_COLOURS.get(branch, "#7f7f7f")


def path_panels(doc: dict[str, Any], out: Path, name: str) -> str:
    """Small multiples: the path in the workspace, one panel per solver (and the exact track).

    Each step is coloured by the branch reached (grey: no branch); a red x marks a
    failed step, a black star a flip.
    """
    targets = np.array(doc["targets"])
    solvers = [r["solver"] for r in doc["solvers"]]
    panels = ["exact", *solvers]
    cols = min(4, len(panels))
    rows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.5 * rows), squeeze=False)
    reach = doc["reach"]
    for ax, panel in zip(axes.flat, panels, strict=False):
        circle = plt.Circle((0, 0), reach, fill=False, lw=0.6, color="#bbbbbb")
        ax.add_patch(circle)
        if panel == "exact":
            labels = doc["exact"]["track"]
            ok = [bool(lab) for lab in labels]
        else:
            steps = [s for s in doc["steps"] if s["solver"] == panel]
            labels = [s["branch"] if s["success"] else "" for s in steps]
            ok = [s["success"] for s in steps]
            flips = [s["step"] for s in steps if s["flip"]]
            if flips:
                ax.plot(targets[flips, 0], targets[flips, 1], "k*", ms=9, zorder=4)
        colours = [_colour(lab) for lab in labels]
        good = np.array(ok, dtype=bool)
        if good.any():
            ax.scatter(targets[good, 0], targets[good, 1], s=9, c=np.array(colours)[good], zorder=3)
        if (~good).any():
            ax.plot(targets[~good, 0], targets[~good, 1], "x", color="#d62728", ms=4, zorder=3)
        ax.plot(0, 0, "k+", ms=6)
        ax.set_title(panel if panel != "exact" else "exact best track", fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlim(-1.1 * reach, 1.1 * reach)
        ax.set_ylim(-1.1 * reach, 1.1 * reach)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(panels) :]:
        ax.axis("off")
    used = sorted(
        {b for s in doc["steps"] for b in [s["branch"]] if b} | set(doc["exact"]["track"]) - {""}
    )
    handles = [Line2D([], [], ls="", marker="o", color=_colour(b), label=b) for b in used]
    handles += [
        Line2D([], [], ls="", marker="x", color="#d62728", label="failed"),
        Line2D([], [], ls="", marker="*", color="k", label="flip"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(out / name, dpi=DPI, metadata=METADATA)
    plt.close(fig)
    return name


def joint_trajectories(doc: dict[str, Any], out: Path, name: str) -> str:
    """Each joint over s: the legal exact branches, the exact track and the solvers' steps."""
    s = np.array(doc["s"])
    n = len(doc["path"]["q_start"])
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 1.9 * n), sharex=True, squeeze=False)
    for j, ax in enumerate(axes[:, 0]):
        for label, qs in doc["branches"].items():
            y = np.array([np.nan if q is None else q[j] for q in qs])
            ax.plot(s, y, lw=0.8, color=_colour(label), alpha=0.5, label=f"exact {label}")
        track = np.array([np.nan if q is None else q[j] for q in doc["exact"]["q"]])
        ax.plot(s, track, lw=3.0, color="#999999", alpha=0.5, label="exact best track")
        for k, r in enumerate(doc["solvers"]):
            steps = [st for st in doc["steps"] if st["solver"] == r["solver"]]
            y = np.array([st["q"][j] if st["success"] else np.nan for st in steps])
            ax.plot(s, y, lw=1.0, marker=".", ms=2, label=r["solver"], **solver_style(k))
        ax.set_ylabel(f"q{j + 1}", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[-1, 0].set_xlabel("s [m]", fontsize=8)
    axes[0, 0].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    fig.savefig(out / name, dpi=DPI, metadata=METADATA)
    plt.close(fig)
    return name
