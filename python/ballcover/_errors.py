"""The exceptions of ``ballcover``: one class per kind of library error.

Each derives from :class:`BallcoverError` and from the built-in exception a
Python user would catch for it, so ``except ValueError`` catches a refused
mesh and ``except OSError`` an unreadable file. The message is the
library's (the same text the command line prints), with the location it
names: the file and line, the triangle, vertex or edge, the array row.
"""

from __future__ import annotations

from typing import Any, Optional


class BallcoverError(Exception):
    """Base class of every error raised by ballcover."""


class SettingsError(BallcoverError, ValueError):
    """An option is invalid (an offset of ``-1%``, ``cover="volume"``, a
    count of 0): the command line's usage errors."""


class MeshError(BallcoverError, ValueError):
    """The mesh is refused, or the arrays are not a mesh (wrong shape or
    dtype, a face index out of range).

    ``report`` holds the check report (the dict :func:`ballcover.check`
    returns, with every defect and where it is) when the mesh was read but
    refused, else ``None``.
    """

    report: Optional[dict[str, Any]] = None


class BallsError(BallcoverError, ValueError):
    """Ball arrays handed to :func:`ballcover.verify` do not fit together
    (a centre without a radius, a wrong shape)."""


class ReadError(BallcoverError, OSError):
    """A mesh file could not be read: missing, a folder, too large, or not
    valid in its format. ``source`` names the file; ``line`` (text formats,
    1-based) or ``offset`` (binary data, in bytes) says where, when the
    error is at one place."""

    source: Optional[str] = None
    line: Optional[int] = None
    offset: Optional[int] = None


class WriteError(BallcoverError, OSError):
    """An output could not be written (the robot's output folder)."""


class RobotError(BallcoverError, ValueError):
    """A URDF cannot be read as a robot (malformed XML with its line, a joint
    to a link that does not exist) or a link's solid is refused."""


class MemoryLimitError(BallcoverError, MemoryError):
    """The set cover's estimated peak memory is above the memory limit
    (``Settings.limits.memory_limit``, 90% of the available memory by
    default): refused before it starts. The message gives the estimate, the
    limit and the largest offset that would fit."""


class InternalError(BallcoverError, RuntimeError):
    """A bug in ballcover: the computed balls failed their own independent
    check, or a proven lower bound exceeds the cover found. Nothing wrong
    with the input; please report it with the mesh."""

    report: Optional[dict[str, Any]] = None


class BallcoverWarning(UserWarning):
    """What the command line prints as ``warning:``: an offset above 100% of
    the box, a vertex cover that leaves much of the surface bare."""


__all__ = [
    "BallcoverError",
    "SettingsError",
    "MeshError",
    "BallsError",
    "ReadError",
    "WriteError",
    "RobotError",
    "MemoryLimitError",
    "InternalError",
    "BallcoverWarning",
]
