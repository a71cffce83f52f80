"""What a comparison run does, and its work cut into chunks.

A :class:`RunSpec` names the chain, the solver specs, the options common to
every solver, the verdict's tolerances, the target sets and the seed. The work
is cut into fixed chunks (:data:`CHUNK` targets with all their guesses), in
output order: each chunk's results depend on nothing
but the chunk, so any number of workers gives the same rows.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

from ikcompare.compare.targets import Target
from ikcompare.folders import check_name
from ikcompare.models import Chain, ChainModel
from ikcompare.models.exceptions import ChainError, SolverError
from ikcompare.models.tolerances import Tolerances
from ikcompare.solvers import closed_form
from ikcompare.solvers.closed_form.solutions import Solutions
from ikcompare.solvers.config.resolve import SolverConfig, resolve
from ikcompare.solvers.core.spec import check_spec_list
from ikcompare.solvers.peers.config import PeerConfig
from ikcompare.solvers.solver import build_solver
from ikcompare.solvers.solver_protocol import AnySolver

BASE_SOLVERS = ("dls", "dls_restarts", "dls_nolimits", "qp", "qp[backend=osqp]")
#: The sample solvers beside :data:`BASE_SOLVERS` (a study or CHAIN report that names no
#: solvers): QP IK through qpsolvers with OSQP (milliseconds per solve).
BASE_SAMPLED = ("qp_qpsolvers[backend=osqp]",)
#: Targets of the sample (the run's first ones, with all their initial guesses): a sample
#: solver takes milliseconds per solve, and 10 targets with all their guesses (about 60 runs)
#: show its success, its agreement and its cost.
SAMPLE_TARGETS = 10
#: Targets per chunk (each with all its guesses; a batched call per solver).
CHUNK = 100


@dataclass(frozen=True)
class RunSpec:
    """What one comparison run does.

    Attributes:
        name: Report name (folder under the output folder).
        chain: The chain.
        solvers: Numerical solver specs (``NAME[key=value,...]``), run on every target.
        sampled: Solver specs run on the *sample* only: the first ``sample_targets``
            targets with all their initial guesses (for solvers too slow for every
            target). Their rows follow the others' in ``results.csv.gz``; they are in no
            map, and never a candidate for "best", "fastest" or a recommendation.
        sample_targets: Targets of the sample (at most :data:`CHUNK`).
        common: Options applied to every solver they exist for (command-line flags).
        tolerances: The verdict's tolerances.
        pose: Pose targets (x, y, φ) instead of position targets (RRR only).
        n_legal: Targets reachable within limits.
        n_disc: Targets uniform over the disc of radius reach.
        grid: Side of the success map's target grid (0: none), fixed initial guess only.
        n_random: Random initial guesses per target.
        basin_targets: Targets of basin-of-attraction maps.
        basin_grid: Side of the initial-guess grid of a basin map.
        starts: Random legal starts per target of the random-starts study (0: none).
        start_targets: Targets of that study (the first ones reachable within limits).
        prob_grid: Side of the success-probability map's target grid (0, the default:
            none; a study file asks for it), at most ``grid`` (the success map's).
        prob_starts: Random legal starts per cell of that map.
        seed: Seed of everything random.
        title: One line describing the run.
        scalar: Solve one target at a time even where the batched engine applies.
        zero_start: Add the start kind ``zero`` (q = 0 clipped into the limits) to
            every target's guesses.
    """

    name: str
    chain: Chain
    solvers: tuple[str, ...]
    sampled: tuple[str, ...] = ()
    sample_targets: int = SAMPLE_TARGETS
    common: dict[str, Any] = field(default_factory=dict)
    tolerances: Tolerances = field(default_factory=Tolerances)
    pose: bool = False
    n_legal: int = 200
    n_disc: int = 200
    grid: int = 200
    n_random: int = 2
    basin_targets: int = 2
    basin_grid: int = 200
    starts: int = 32
    start_targets: int = 100
    prob_grid: int = 0
    prob_starts: int = 8
    seed: int = 0
    title: str = ""
    scalar: bool = False
    zero_start: bool = False

    def __post_init__(self) -> None:
        """Refuse a bad report name, and pose targets on a chain without a pose closed form."""
        check_name(self.name, "report name")
        check_spec_list(self.solvers, f"report {self.name}: solvers")
        check_spec_list(self.sampled, f"report {self.name}: sample solvers")
        both = sorted(set(self.solvers) & set(self.sampled))
        if both:
            raise SolverError(
                f"report {self.name}: {both[0]!r} is both a solver and a sample solver "
                "(name it once)",
                value=both[0],
            )
        if not 1 <= self.sample_targets <= CHUNK:
            raise SolverError(
                f"report {self.name}: sample targets {self.sample_targets} out of range "
                f"(expected 1 to {CHUNK})",
                value=self.sample_targets,
            )
        if self.pose and self.chain.topology != "RRR":
            raise ChainError(
                f"pose targets (x, y, phi) need an RRR chain; {self.chain.name!r} is "
                f"{self.chain.topology} (use position targets)",
                value=self.chain.topology,
            )

    @cached_property
    def configs(self) -> dict[str, SolverConfig | PeerConfig]:
        """Each solver spec's resolved config (raises on a bad spec or a conflict).

        Resolved once per spec object, on first use, and carried with it to the
        workers (pickled with the spec): a run resolves each solver once.
        """
        return {s: resolve(s, self.common) for s in self.all_solvers}

    @property
    def all_solvers(self) -> tuple[str, ...]:
        """Every solver spec of the run: the solvers, then the sample solvers."""
        return self.solvers + self.sampled

    def solver(self, model: ChainModel, spec: str, trace: bool = False) -> AnySolver:
        """The solver of ``spec`` on ``model``, from its resolved config (``trace``: traced)."""
        config = self.configs[spec]
        if trace and isinstance(config, SolverConfig):
            config = dataclasses.replace(config, loop=dataclasses.replace(config.loop, trace=True))
        return build_solver(model, config)


@dataclass(frozen=True)
class Chunk:
    """A unit of work: some targets with all their guesses.

    ``solutions``: the targets' exact solutions (the closed form), or None until the
    process that runs the chunk solves them (:meth:`solved`): the workers solve the
    closed forms of their own chunks, side by side, and none is pickled.
    """

    index: int
    targets: tuple[Target, ...]
    solutions: tuple[Solutions, ...] | None = None

    def solved(self, model: ChainModel) -> Chunk:
        """This chunk with its targets' exact solutions (itself if it has them)."""
        if self.solutions is not None:
            return self
        sols = tuple(closed_form.solve(model, t.values) for t in self.targets)
        return dataclasses.replace(self, solutions=sols)

    @property
    def exact(self) -> tuple[Solutions, ...]:
        """The targets' exact solutions (ValueError before :meth:`solved`)."""
        if self.solutions is None:
            raise ValueError(f"chunk {self.index}: its exact solutions are not solved yet")
        return self.solutions


def basin_targets(
    spec: RunSpec, targets: Sequence[Target], exact: Mapping[int, Solutions]
) -> list[Target]:
    """Targets for basin maps: prefer ones with two legal branches, then one legal branch."""
    picks: list[Target] = []
    by_legal: dict[int, list[Target]] = {}
    for t in targets:
        if t.set != "legal":
            continue
        n_legal = len(exact[t.id].legal_labels)
        by_legal.setdefault(n_legal, []).append(t)
        if len(by_legal.get(2, [])) >= 1 and len(by_legal.get(1, [])) >= 1:
            break
    for k in (2, 1):
        picks.extend(by_legal.get(k, [])[:1])
    for t in by_legal.get(2, [])[1:] + by_legal.get(1, [])[1:]:
        if len(picks) >= spec.basin_targets:
            break
        picks.append(t)
    return picks[: spec.basin_targets]


def make_chunks(spec: RunSpec, targets: Sequence[Target]) -> list[Chunk]:
    """The run's chunks of targets, in output order (their exact solutions not yet solved)."""
    return [
        Chunk(k, tuple(targets[s : s + CHUNK])) for k, s in enumerate(range(0, len(targets), CHUNK))
    ]


class ExactSolutions(Mapping[int, Solutions]):
    """Every target's exact solutions by target id, each solved (the closed form) on first use.

    The run's plan asks for a few of them (the basin and starts maps' targets, the traces'
    examples); each chunk's are solved by the worker that runs it (:meth:`Chunk.solved`).
    """

    def __init__(self, model: ChainModel, targets: Sequence[Target]) -> None:
        self._model = model
        self._targets = {t.id: t for t in targets}
        self._solved: dict[int, Solutions] = {}

    def __getitem__(self, target_id: int) -> Solutions:
        sol = self._solved.get(target_id)
        if sol is None:
            sol = closed_form.solve(self._model, self._targets[target_id].values)
            self._solved[target_id] = sol
        return sol

    def __iter__(self) -> Iterator[int]:
        return iter(self._targets)

    def __len__(self) -> int:
        return len(self._targets)
