"""Exceptions raised by ikcompare.

Every error a user can cause (bad numbers, unknown names, malformed files) is an
:class:`IKCompareError`. Its message names the offending value and what was
expected, so that the command line can print it as one line and exit with
status 2. Non-convergence of a numerical solver is *not* an error: it is
reported through :attr:`ikcompare.solvers.IKResult.status`.
"""

from __future__ import annotations


class IKCompareError(Exception):
    """Base class of every exception raised on purpose by ikcompare."""


class ChainError(IKCompareError, ValueError):
    """A chain description is invalid (lengths, limits, joint types).

    Attributes:
        joint: Name of the offending joint, or None when the chain as a whole is at fault.
        value: The offending value.
    """

    def __init__(self, message: str, joint: str | None = None, value: object = None) -> None:
        super().__init__(message)
        self.joint = joint
        self.value = value


class ChainFileError(IKCompareError, ValueError):
    """A chain TOML file, case file or URDF file is missing or malformed.

    Attributes:
        path: The file at fault.
    """

    def __init__(self, message: str, path: str | None = None) -> None:
        super().__init__(message)
        self.path = path


class ResultsFileError(ChainFileError):
    """A results file of a report is missing or does not match its row type."""


class NotPlanarError(IKCompareError, ValueError):
    """A URDF chain cannot be reduced to a planar chain (the reason is in the message)."""


class UnknownChainError(IKCompareError, KeyError):
    """A chain name is neither a preset, a robot name nor an existing file.

    Attributes:
        name: The name that was asked for.
        choices: The valid names.
    """

    def __init__(self, name: str, choices: list[str]) -> None:
        super().__init__(name)
        self.name = name
        self.choices = choices

    def __str__(self) -> str:
        """Message naming the unknown chain and the valid choices."""
        return (
            f"unknown chain {self.name!r}: expected one of {', '.join(self.choices)}, "
            "or a path to a .toml or .urdf file"
        )


class TargetError(IKCompareError, ValueError):
    """A target is malformed: wrong length, NaN or infinite coordinates.

    Attributes:
        value: The offending target.
    """

    def __init__(self, message: str, value: object = None) -> None:
        super().__init__(message)
        self.value = value


class SolverError(IKCompareError, ValueError):
    """A numerical solver was misused: unknown name, bad option, wrong q0 size.

    Attributes:
        value: The offending value.
    """

    def __init__(self, message: str, value: object = None) -> None:
        super().__init__(message)
        self.value = value


class UnknownSolverError(SolverError, KeyError):
    """A solver or QP backend name is not known.

    Attributes:
        name: The name that was asked for.
        choices: The valid names.
    """

    def __init__(self, name: str, choices: list[str], kind: str = "solver") -> None:
        super().__init__(name, value=name)
        self.name = name
        self.choices = choices
        self.kind = kind

    def __str__(self) -> str:
        """Message naming the unknown solver and the valid choices."""
        return f"unknown {self.kind} {self.name!r}: expected one of {', '.join(self.choices)}"


class PeerNotInstalledError(SolverError):
    """A peer library is named (a solver spec, a report set) but not installed."""


class CaseFileError(ChainFileError):
    """A joint-limit case file is malformed."""


class ReportFolderError(IKCompareError, ValueError):
    """A report's name or folder is refused: a bad name, or a folder it may not replace.

    Attributes:
        value: The offending name or folder.
    """

    def __init__(self, message: str, value: object = None) -> None:
        super().__init__(message)
        self.value = value


class IKCompareWarning(UserWarning):
    """A rule was applied to questionable input (e.g. an empty URDF joint range)."""
