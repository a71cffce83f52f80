"""Find a chain by name: a preset, an example-robot-data robot, or a file path."""

from __future__ import annotations

from pathlib import Path

from ikcompare.models.chain import Chain
from ikcompare.models.chain_file import load_chain_file
from ikcompare.models.exceptions import ChainFileError, UnknownChainError
from ikcompare.models.presets import PRESETS
from ikcompare.models.robots import ROBOTS, robot_chain
from ikcompare.models.urdf_chain import urdf_chain


def chain_names() -> list[str]:
    """Every chain name :func:`load_chain` accepts (presets, then robots)."""
    return [*PRESETS, *ROBOTS]


def load_chain(spec: str, tip: str | None = None) -> Chain:
    """The chain named ``spec``: a preset, a robot name, or a ``.toml`` / ``.urdf`` path.

    Args:
        spec: Chain name or path.
        tip: Tip frame, required for a ``.urdf`` path.

    Raises:
        UnknownChainError: ``spec`` names nothing known.
        ChainFileError: the file is missing or malformed.
    """
    if spec in PRESETS:
        return PRESETS[spec]()
    if spec in ROBOTS:
        return robot_chain(spec)
    suffix = Path(spec).suffix.lower()
    if suffix == ".toml":
        return load_chain_file(spec)
    if suffix == ".urdf":
        if not tip:
            raise ChainFileError(
                f"URDF chain {spec!r} needs a tip frame: pass --tip FRAME", path=spec
            )
        return urdf_chain(spec, tip)
    raise UnknownChainError(spec, chain_names())
