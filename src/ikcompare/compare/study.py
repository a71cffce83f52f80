"""Study files: a report described as data (``ikcompare report STUDY.toml``).

.. code-block:: toml

    [study]
    name = "rr_limited"                  # the report's folder
    title = "RR arm with q2 in [0.1, 2.6]"
    chain = "rr_limited"                 # like CHAIN: preset, robot, chain file or URDF
    tip = "tool0"                        # a URDF's tip frame
    lengths = [1.0, 0.7]                 # optional overrides [m]
    limits = [[-3.1416, 3.1416], [0.1, 2.6]]
    solvers = ["dls", "lm", "qp[backend=daqp]"]
    sample_solvers = ["qp_qpsolvers[backend=osqp]"]  # on the sample only (the default
                                         # without solvers; none when solvers is given)
    sample_targets = 10                  # the sample: the first targets (at most 100)
    pose = false                         # pose targets (RRR only)
    legal_targets = 200                  # reachable within limits
    disc_targets = 200                   # uniform over the disc
    random_guesses = 2
    zero_start = false                   # add the start kind zero
    grid = 200                           # success map side (0: none)
    basin_targets = 2
    basin_grid = 200
    starts = 32                          # random-starts study (0: none)
    start_targets = 100
    seed = 0

Every key but ``name`` and ``chain`` is optional (the defaults above are
:class:`~ikcompare.compare.plan.RunSpec`'s). Keys are typed and bounded like the
command line's; an unknown key is an error. A path in ``chain`` is relative to
the study file. The committed default set is a folder of such files
(``ikcompare/data/studies``), read in file-name order.
"""

from __future__ import annotations

import importlib.resources
import warnings
from pathlib import Path
from typing import Any

from ikcompare.compare.plan import BASE_SAMPLED, BASE_SOLVERS, RunSpec
from ikcompare.folders import check_name
from ikcompare.models import Chain, load_chain
from ikcompare.models.exceptions import CaseFileError, IKCompareError
from ikcompare.models.tolerances import Tolerances
from ikcompare.models.toml_fields import Fields, parse_toml
from ikcompare.solvers.config.resolve import CLOSED_FORM
from ikcompare.solvers.core.spec import check_spec_list

#: Bounds of the sizes a study may ask for (as on the command line).
MAX_TARGETS = 100_000
MAX_GRID = 400
MAX_STARTS = 1000
MAX_GUESSES = 100
KEYS = (
    "name", "title", "chain", "tip", "lengths", "limits", "solvers", "pose", "legal_targets",
    "disc_targets", "random_guesses", "zero_start", "grid", "basin_targets", "basin_grid",
    "starts", "start_targets", "probability_grid", "probability_starts", "seed",
    "sample_solvers", "sample_targets",
)  # fmt: skip
#: Integer keys → (RunSpec field, largest value).
SIZES = {
    "legal_targets": ("n_legal", MAX_TARGETS),
    "disc_targets": ("n_disc", MAX_TARGETS),
    "random_guesses": ("n_random", MAX_GUESSES),
    "grid": ("grid", MAX_GRID),
    "basin_targets": ("basin_targets", 10),
    "basin_grid": ("basin_grid", MAX_GRID),
    "starts": ("starts", MAX_STARTS),
    "start_targets": ("start_targets", MAX_TARGETS),
    "probability_grid": ("prob_grid", 100),
    "probability_starts": ("prob_starts", 64),
    "sample_targets": ("sample_targets", 100),
    "seed": ("seed", 2**63 - 1),
}


class StudyFileError(CaseFileError):
    """A study file is missing or malformed."""


def is_study(path: str) -> bool:
    """Whether ``path`` is a TOML file with a ``[study]`` table (not a chain file)."""
    file = Path(path)
    if file.suffix.lower() != ".toml" or not file.is_file():
        return False
    try:
        return "study" in parse_toml(file.read_bytes(), path, StudyFileError, "study file")
    except StudyFileError:
        return False


def study_chain(f: Fields, base_dir: Path) -> Chain:
    """The chain of a ``[study]`` table (``chain``, relative to the file; ``tip``; ``limits``)."""
    chain_spec = f.string("chain")
    if chain_spec.endswith((".toml", ".urdf")) and not Path(chain_spec).is_absolute():
        chain_spec = str(base_dir / chain_spec)
    limits = f.pairs("limits")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a URDF rule applied is stated in the chain's notes
        return load_chain(
            chain_spec,
            tip=f.string("tip") if f.has("tip") else None,
            limits=list(limits) if limits else None,
        )


def parse_study(
    data: bytes,
    source: str,
    base_dir: Path,
    common: dict[str, Any] | None = None,
    tolerances: Tolerances | None = None,
) -> RunSpec:
    """The run a study document describes (see the module for the keys)."""
    doc = parse_toml(data, source, StudyFileError, "study file")
    top = Fields(doc, f"study file {source!r}", StudyFileError)
    top.allow(["study"])
    f = Fields(doc.get("study"), f"{source}: [study]", StudyFileError)
    f.allow(KEYS)
    name = check_name(f.string("name"), f"{source}: [study] name")
    chain = study_chain(f, base_dir)
    lengths = f.numbers("lengths")
    if lengths is not None:
        chain = chain.with_lengths(list(lengths))
    kw: dict[str, Any] = {}
    for key, (field, most) in SIZES.items():
        v = f.table.get(key)
        if v is None:
            continue
        zero_ok = ("grid", "basin_targets", "basin_grid", "starts", "seed", "probability_grid")
        low = 0 if key in zero_ok else 1
        if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= most:
            raise f.fail(key, f"an integer from {low} to {most}")
        kw[field] = v
    for key, field in (("solvers", "solvers"), ("sample_solvers", "sampled")):
        specs = f.strings(key)
        if specs is not None and key == "solvers":  # as --solvers: every report has the
            specs = [s for s in specs if s.strip() != CLOSED_FORM]  # closed form (alone: [])
        if specs is not None:
            try:
                kw[field] = check_spec_list(specs, f"{source}: [study] {key}")
            except IKCompareError as exc:
                raise StudyFileError(str(exc), path=source) from None
    for flag, field in (("pose", "pose"), ("zero_start", "zero_start")):
        v = f.boolean(flag)
        if v is not None:
            kw[field] = v
    if "solvers" not in kw and "sampled" not in kw:
        kw["sampled"] = BASE_SAMPLED  # with the default solvers, their default sample solvers
    spec = RunSpec(
        name=name,
        chain=chain,
        solvers=kw.pop("solvers", BASE_SOLVERS),
        common=dict(common or {}),
        tolerances=tolerances or Tolerances(),
        title=f.label("title", default=""),
        **kw,
    )
    _ = spec.configs  # every solver spec resolved now: a bad one names this file
    return spec


def load_study(
    path: str, common: dict[str, Any] | None = None, tolerances: Tolerances | None = None
) -> RunSpec:
    """The run of the study file at ``path``."""
    file = Path(path)
    if not file.is_file():
        raise StudyFileError(f"study file {path!r} does not exist", path=path)
    return parse_study(file.read_bytes(), path, file.parent, common, tolerances)


def default_studies(
    common: dict[str, Any] | None = None, tolerances: Tolerances | None = None
) -> list[RunSpec]:
    """The committed default set: the package's study files, in file-name order."""
    folder = importlib.resources.files("ikcompare").joinpath("data/studies")
    specs = []
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            specs.append(parse_study(entry.read_bytes(), entry.name, Path("."), common, tolerances))
    return specs
