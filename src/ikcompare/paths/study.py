"""Path studies: a path report described as data (``[study]`` with ``[[path]]`` tables).

.. code-block:: toml

    [study]
    name = "paths_rr_limited"           # the report's folder
    title = "..."
    chain = "rr_limited"                # like CHAIN; limits = [[lo, hi], ...] overrides
    solvers = ["dls", "qp", "lm"]
    peers = true                        # add every installed peer library (peer:NAME)
    pose = false                        # pose targets (RRR): every path gives phi
    random_lines = 3                    # K seeded random short lines inside the legal set
    random_length = 0.3                 # their length [m]
    seed = 0

    [[path]]
    name = "seam"
    about = "what a correct solver does here"
    kind = "line"                       # line | arc | circle | polyline | points
    points = [[-1.2, -1.2], [-1.2, 0.0]]
    centre = [0.0, 0.0]                 # arc, circle
    radius = 1.2                        # arc, circle
    angles = [0.0, 2.2]                 # arc: [a0, a1]; circle: [a0]
    phi = [0.0, 0.5]                    # pose: constant [phi] or linear [phi0, phi1]
    steps = 100
    start = "elbow_down"                # fixed | a branch label | [q1, q2, ...]

Keys are typed and bounded (:mod:`ikcompare.paths.geometry`); an unknown key is an
error. The committed path studies are ``ikcompare/data/paths/*.toml``.
"""

from __future__ import annotations

import importlib.resources
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ikcompare.compare.study import StudyFileError, study_chain
from ikcompare.folders import check_name
from ikcompare.models import Chain
from ikcompare.models.exceptions import IKCompareError
from ikcompare.models.toml_fields import Fields, parse_toml
from ikcompare.paths.geometry import KINDS, MAX_STEPS, STEPS, PathSpec
from ikcompare.solvers.core.spec import check_spec_list

STUDY_KEYS = ("name", "title", "chain", "tip", "limits", "solvers", "peers", "pose", "random_lines",
              "random_length", "seed")  # fmt: skip
PATH_KEYS = ("name", "about", "kind", "points", "centre", "radius", "angles", "phi", "steps",
             "start")  # fmt: skip
#: Most random lines of one study.
MAX_RANDOM = 50


@dataclass(frozen=True)
class PathCase:
    """One path of a study: the path, its start, and what a correct solver does there."""

    spec: PathSpec
    start: str | tuple[float, ...]
    about: str


@dataclass(frozen=True)
class PathStudy:
    """A path report: a chain, solvers and paths."""

    name: str
    title: str
    chain: Chain
    solvers: tuple[str, ...]
    pose: bool
    paths: tuple[PathCase, ...]
    seed: int = 0


def _path(table: Any, where: str) -> PathCase:
    f = Fields(table, where, StudyFileError)
    f.allow(PATH_KEYS)
    kind = f.string("kind", choices=KINDS)
    name = check_name(f.string("name"), f"{where} name")
    steps = f.table.get("steps", STEPS)
    if isinstance(steps, bool) or not isinstance(steps, int) or not 2 <= steps <= MAX_STEPS:
        raise f.fail("steps", f"an integer from 2 to {MAX_STEPS}")
    raw = f.table.get("points", [])
    if not isinstance(raw, list) or not all(isinstance(p, list) for p in raw):
        raise f.fail("points", "a list of [x, y] (or [x, y, phi]) points")
    points = tuple(tuple(float(v) for v in p) for p in raw)
    if kind in ("arc", "circle"):
        centre = f.numbers("centre", 2)
        if centre is None:
            raise f.fail("centre", "[cx, cy] [m]")
        points = (centre,)
    start: str | tuple[float, ...] = "fixed"
    if "start" in f.table:
        v = f.table["start"]
        start = f.string("start") if isinstance(v, str) else f.numbers("start") or ()
    spec = PathSpec(
        kind,
        points,
        f.number("radius") or 0.0,
        f.numbers("angles") or (),
        steps,
        f.numbers("phi") or (),
        name,
    )
    return PathCase(spec, start, f.string("about", default=""))


def _random_lines(chain: Chain, k: int, length: float, seed: int) -> list[PathCase]:
    """``k`` seeded short lines from the FK of random legal q, in a random direction."""
    model = chain.build()
    rng = np.random.default_rng([seed, 21])
    lo, hi = np.maximum(chain.lower, -math.pi), np.minimum(chain.upper, math.pi)
    out = []
    for i in range(k):
        p = model.fk(lo + rng.random(chain.n) * (hi - lo))
        a = rng.uniform(-math.pi, math.pi)
        q = (float(p[0] + length * math.cos(a)), float(p[1] + length * math.sin(a)))
        spec = PathSpec("line", ((float(p[0]), float(p[1])), q), steps=50, name=f"random_{i + 1}")
        out.append(PathCase(spec, "fixed", "a seeded random short line from a legal pose"))
    return out


def parse_path_study(data: bytes, source: str, base_dir: Path) -> PathStudy:
    """The path study a document describes (see the module)."""
    doc = parse_toml(data, source, StudyFileError, "path study file")
    top = Fields(doc, f"path study file {source!r}", StudyFileError)
    top.allow(["study", "path"])
    f = Fields(doc.get("study"), f"{source}: [study]", StudyFileError)
    f.allow(STUDY_KEYS)
    name = check_name(f.string("name"), f"{source}: [study] name")
    chain = study_chain(f, base_dir)
    try:
        solvers = check_spec_list(f.strings("solvers") or ("dls", "qp", "lm"), f"{source}: solvers")
    except IKCompareError as exc:
        raise StudyFileError(str(exc), path=source) from None
    if f.boolean("peers"):
        from ikcompare.solvers.peers.registry import installed_peers

        solvers = (*solvers, *(p for p in installed_peers()[0] if p not in solvers))
    tables = doc.get("path", [])
    if not isinstance(tables, list) or not tables:
        raise StudyFileError(f"{source}: expected [[path]] tables", path=source)
    paths = [_path(t, f"{source}: [[path]] {i + 1}") for i, t in enumerate(tables)]
    k = f.table.get("random_lines", 0)
    if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k <= MAX_RANDOM:
        raise f.fail("random_lines", f"an integer from 0 to {MAX_RANDOM}")
    length = f.number("random_length") or 0.3
    seed = f.table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise f.fail("seed", "an integer from 0 to 2**63 - 1")
    paths += _random_lines(chain, k, length, seed)
    names = [p.spec.name for p in paths]
    if len(set(names)) != len(names):
        raise StudyFileError(f"{source}: two paths share a name", path=source)
    return PathStudy(
        name, f.string("title", default=name), chain, solvers, bool(f.boolean("pose")),
        tuple(paths), seed,
    )  # fmt: skip


def default_path_studies() -> list[PathStudy]:
    """The committed path studies (``ikcompare/data/paths``), in file-name order."""
    folder = importlib.resources.files("ikcompare").joinpath("data/paths")
    out = []
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            out.append(parse_path_study(entry.read_bytes(), entry.name, Path(".")))
    return out
