"""Find a chain by name: a preset, an example-robot-data robot, or a file path."""

from __future__ import annotations

from pathlib import Path

from ikcompare.models.chain import Chain
from ikcompare.models.chain_file import load_chain_file
from ikcompare.models.exceptions import ChainError, ChainFileError, UnknownChainError
from ikcompare.models.presets import PRESETS
from ikcompare.models.robots import ROBOTS, robot_chain
from ikcompare.models.urdf_chain import urdf_chain


def chain_names() -> list[str]:
    """Every chain name :func:`load_chain` accepts (presets, then robots)."""
    return [*PRESETS, *ROBOTS]


def load_chain(
    spec: str, tip: str | None = None, limits: list[tuple[float, float]] | None = None
) -> Chain:
    """The chain named ``spec``: a preset, a robot name, or a ``.toml`` / ``.urdf`` path.

    Args:
        spec: Chain name or path.
        tip: Tip frame, required for a ``.urdf`` path and refused for anything else.
        limits: Joint limits replacing the chain's, one ``(lower, upper)`` per joint
            (a URDF's limit rules, and their warnings, then do not apply).

    Raises:
        UnknownChainError: ``spec`` names nothing known.
        ChainFileError: the file is missing or malformed.
    """
    if not isinstance(spec, str):
        raise ChainError(
            f"load_chain({spec!r}): expected a chain name or a path, as a string "
            f"(e.g. {', '.join(chain_names()[:3])})",
            value=spec,
        )
    if tip is not None and Path(spec).suffix.lower() != ".urdf":
        kind = "a preset" if spec in PRESETS else "a robot" if spec in ROBOTS else "not a URDF"
        raise ChainError(
            f"tip {tip!r} given for chain {spec!r}, which is {kind}: a tip frame applies to a "
            ".urdf chain only (a preset's or robot's tip is fixed); drop it",
            value=tip,
        )
    if spec in PRESETS:
        chain = PRESETS[spec]()
    elif spec in ROBOTS:
        return robot_chain(spec, limits)
    elif Path(spec).suffix.lower() == ".toml":
        chain = load_chain_file(spec)
    elif Path(spec).suffix.lower() == ".urdf":
        if not tip:
            raise ChainFileError(
                f"URDF chain {spec!r} needs a tip frame: pass --tip FRAME", path=spec
            )
        return urdf_chain(spec, tip, limits=limits)
    else:
        raise UnknownChainError(spec, chain_names())
    return chain if limits is None else chain.with_limits(limits)
