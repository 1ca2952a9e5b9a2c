"""Cover a closed triangle mesh with a near-minimal set of balls.

ballcover implements "Approximating Boundary-Triangulated Objects with
Balls": candidate balls centred at the inner Voronoi poles of the mesh
vertices, and a set-cover solver that picks few of them, with a proof of
how far from minimal the result can be. This package is a thin face over
the Rust library, with the command line's options, defaults and messages::

    import ballcover
    vertices, faces = ballcover.load("bunny.obj")
    result = ballcover.cover(vertices, faces, offset="1%")
    print(len(result.radii), "balls, at least", result.lower_bound, "needed")
    result.centers, result.radii          # (k, 3) and (k,) float64 arrays

Meshes are NumPy arrays (``vertices`` ``(n, 3)`` floats, ``faces``
``(m, 3)`` integer indices) or anything array-like, or a
``trimesh.Trimesh``. Every computation releases the GIL, so threads can
cover several meshes at once. Errors are the exceptions of
:mod:`ballcover._errors` (``MeshError``, ``ReadError``, ...), carrying the
library's messages with their locations.
"""

from __future__ import annotations

import json
import operator
import os
import warnings
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _native
from ._errors import (
    BallcoverError,
    BallcoverWarning,
    BallsError,
    InternalError,
    MemoryLimitError,
    MeshError,
    ReadError,
    RobotError,
    SettingsError,
    WriteError,
)

__version__ = _native.version()

__all__ = [
    "Balls",
    "Cover",
    "RobotCover",
    "load",
    "check",
    "cover",
    "cover_file",
    "dataset_row",
    "verify",
    "robot",
    "save",
    "read_balls",
    "BallcoverError",
    "BallcoverWarning",
    "BallsError",
    "InternalError",
    "MemoryLimitError",
    "MeshError",
    "ReadError",
    "RobotError",
    "SettingsError",
    "WriteError",
]

#: An offset as the command line takes it: ``"1%"`` (of the longest
#: bounding-box edge) or a length in mesh units (``0.002`` or ``"0.002"``).
Offset = Union[str, float, int]


@dataclass(frozen=True)
class Cover:
    """The balls that cover a mesh, and the report about them.

    ``centers`` is a ``(k, 3)`` float64 array and ``radii`` a ``(k,)`` one
    (each radius includes the offset), in the order the CLI writes them.
    ``report`` is the dict ``ballcover approx --json`` prints: ball count,
    pure greedy count, proven lower bound, the overhead bounds (LP,
    Theorem 3, Theorem 4), the quality figures, the time of each stage,
    and ``count_search`` when ``count`` was given.
    """

    centers: np.ndarray
    radii: np.ndarray
    report: Dict[str, Any]
    source: str = "<arrays>"

    @property
    def lower_bound(self) -> int:
        """The best proven lower bound on the smallest number of balls."""
        return int(self.report["lower_bound"])

    @property
    def greedy(self) -> Optional[int]:
        """The number of balls of the pure greedy algorithm (the paper's
        Greedy column), or ``None`` when it was not computed."""
        g = self.report.get("greedy_balls")
        return None if g is None else int(g)

    @property
    def offset(self) -> float:
        """The offset used, in mesh units (with ``count``: the one found)."""
        return float(self.report["eps"])

    @property
    def optimal(self) -> bool:
        """Whether the number of balls is proven to be the smallest."""
        return bool(self.report["optimal"])

    def __len__(self) -> int:
        return int(self.radii.shape[0])

    def save(
        self,
        path: Union[str, "os.PathLike[str]"],
        *,
        format: Optional[str] = None,
        link: str = "base_link",
        subdivisions: int = 2,
    ) -> None:
        """Writes the balls as ``ballcover approx -o PATH`` does (see
        :func:`save`); a JSON file also holds the report under ``report``,
        so ``ballcover verify`` and :func:`read_balls` read it back."""
        save(path, self.centers, self.radii, format=format, link=link,
             subdivisions=subdivisions, _report=self.report)

    def row(self) -> Dict[str, Any]:
        """One flat row for a table of many meshes (see the dataset recipe):
        source, points, balls, bounds, offset, quality and seconds."""
        r = self.report
        q = r.get("quality") or {}
        t = r.get("timings_ms") or {}
        return {
            "mesh": self.source,
            "points": r["points"],
            "balls": r["ball_count"],
            "lower_bound": r["lower_bound"],
            "greedy": r.get("greedy_balls"),
            "optimal": r["optimal"],
            "offset": r["eps"],
            "offset_percent": r["offset_percent"],
            "surface_coverage": q.get("surface_coverage"),
            "max_protrusion": q.get("max_protrusion"),
            "seconds": (t.get("total", 0.0) + t.get("quality", 0.0) + t.get("verify", 0.0)) / 1e3,
        }


@dataclass(frozen=True)
class Balls:
    """The balls of one link: ``centers`` ``(k, 3)`` and ``radii`` ``(k,)``,
    in the link's own frame."""

    centers: np.ndarray
    radii: np.ndarray

    def __len__(self) -> int:
        return int(self.radii.shape[0])


@dataclass(frozen=True)
class RobotCover:
    """A whole robot's balls: ``links`` maps each link name (in URDF order)
    to its :class:`Balls`; ``report`` is ``balls.json`` as a dict (per link
    its balls, offset, lower bound, quality, source and mesh files, and the
    ``count`` search); ``files`` lists what was written to ``output``."""

    links: Dict[str, Balls]
    report: Dict[str, Any]
    files: List[str] = field(default_factory=list)

    @property
    def total_balls(self) -> int:
        """The number of balls over all links."""
        return sum(len(b) for b in self.links.values())


def _warn(messages: Iterable[str]) -> None:
    for w in messages:
        warnings.warn(w, BallcoverWarning, stacklevel=3)


def _option_text(value: Any, name: str) -> Optional[str]:
    """An option for the library's command-line parser: text as it is, a
    number as its shortest exact decimal (so ``0.002`` means what
    ``--offset 0.002`` means)."""
    if value is None:
        return None
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        raise SettingsError(f"{name}: expected a number or a text like '1%', got {value!r}")
    try:
        return repr(float(value))
    except (TypeError, ValueError):
        raise SettingsError(
            f"{name}: expected a number or a text like '1%', got {value!r}"
        ) from None


def _whole(value: Any, name: str) -> int:
    """A whole number (not a bool), or a :class:`SettingsError` naming the option."""
    if not isinstance(value, bool):
        try:
            return operator.index(value)
        except TypeError:
            pass
    raise SettingsError(f"{name}: expected a whole number, got {value!r}")


def _count_text(count: Any) -> Optional[str]:
    return None if count is None else str(_whole(count, "count"))


def _threads(threads: Any) -> Optional[int]:
    if threads is None:
        return None
    n = _whole(threads, "threads")
    if n < 1:
        raise SettingsError(f"threads must be at least 1 (or None for one per core), got {n}")
    return n


def _choice(value: Any, name: str) -> str:
    if not isinstance(value, str):
        raise SettingsError(f"{name}: expected a text, got {value!r}")
    return value


def _as_array(a: Any, what: str) -> np.ndarray:
    try:
        return np.asarray(a)
    except (TypeError, ValueError) as e:
        raise MeshError(f"{what}: cannot be read as an array: {e}") from None


def _points(a: Any, what: str, error: type = MeshError) -> np.ndarray:
    """An ``(n, 3)`` C-contiguous float64 array, or ``error`` saying what is
    wrong with ``a`` (its shape or dtype)."""
    arr = _as_array(a, what)
    if arr.dtype.kind not in "fiu":
        raise error(f"{what}: expected real numbers, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise error(f"{what}: expected shape (n, 3), got {arr.shape}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _faces(a: Any) -> np.ndarray:
    """An ``(m, 3)`` C-contiguous int64 array of vertex indices. Floats are
    taken only when every value is a whole number (some tools store
    indices as floats); the range is checked by the library."""
    arr = _as_array(a, "faces")
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise MeshError(f"faces: expected shape (m, 3) (triangles), got {arr.shape}")
    kind = arr.dtype.kind
    if kind == "u" and arr.size and arr.max() > np.iinfo(np.int64).max:
        raise MeshError(f"faces: index {arr.max()} is out of range")
    if kind == "f":
        bad = ~np.isfinite(arr) | (arr != np.round(arr))
        if bad.any():
            r, c = (int(x) for x in np.argwhere(bad)[0])
            raise MeshError(
                f"faces[{r}, {c}] = {arr[r, c].item()!r} is not a whole number: faces are vertex indices"
            )
        if arr.size and np.abs(arr).max() > 2.0**62:
            raise MeshError("faces: an index is far out of range")
    elif kind not in "iu":
        raise MeshError(f"faces: expected integer vertex indices, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _mesh(vertices: Any, faces: Any, source: Optional[str]) -> Tuple[np.ndarray, np.ndarray, str]:
    """The arrays of an array pair or of a ``trimesh.Trimesh`` (anything
    with ``vertices`` and ``faces``, given as ``vertices`` alone)."""
    if faces is None:
        if hasattr(vertices, "vertices") and hasattr(vertices, "faces"):
            mesh = vertices
            name = source or f"<{type(mesh).__name__}>"
            return _points(mesh.vertices, "vertices"), _faces(mesh.faces), name
        raise MeshError(
            "faces: missing; give vertices and faces, or a mesh object with both "
            "(a trimesh.Trimesh)"
        )
    return _points(vertices, "vertices"), _faces(faces), source or "<arrays>"


def load(
    path: Union[str, "os.PathLike[str]"], scale: float = 1.0, *, format: Optional[str] = None
) -> Tuple[np.ndarray, np.ndarray]:
    """Reads a mesh file (OBJ, STL, PLY or OFF) as every ballcover command
    does, and returns ``(vertices, faces)``: ``(n, 3)`` float64 and
    ``(m, 3)`` int64 arrays.

    Vertices with identical positions are welded (STL stores three per
    facet), unreferenced ones dropped, polygons triangulated, and every
    coordinate multiplied by ``scale`` (``0.001`` turns millimetres into
    metres). ``format`` (``"obj"``, ``"stl"``, ``"ply"``, ``"off"``) is
    needed only when the extension does not tell. Raises
    :class:`ReadError` (an ``OSError``) naming the file and the line or
    byte offset.
    """
    return _native.load(str(path), format, float(scale))


def check(
    vertices: Any,
    faces: Any = None,
    *,
    fix_orientation: bool = False,
    inside: str = "auto",
    scale: float = 1.0,
    self_intersections: bool = False,
    source: Optional[str] = None,
) -> Dict[str, Any]:
    """The check report of a mesh, as ``ballcover check --json`` prints it:
    counts, bounding box, longest edge L, area, volume, genus, shells, every
    defect with where it is, the repairs made, ``accepted`` and
    ``inside_method``. A refused mesh is a report with ``accepted`` false,
    not an error; arrays that are not a mesh raise :class:`MeshError`.

    ``fix_orientation``, ``inside`` (``"auto"``, ``"exact"``, ``"winding"``)
    and ``scale`` are the command line's input options;
    ``self_intersections`` also counts triangles that cross others.
    """
    v, f, name = _mesh(vertices, faces, source)
    text = _native.check(
        v, f, name, bool(fix_orientation), _choice(inside, "inside"), float(scale),
        bool(self_intersections),
    )
    return json.loads(text)


def cover(
    vertices: Any,
    faces: Any = None,
    *,
    offset: Optional[Offset] = None,
    count: Optional[int] = None,
    cover: str = "vertices",
    engine: str = "rust",
    time_limit: Optional[float] = None,
    highs_time_limit: Optional[float] = None,
    fix_orientation: bool = False,
    inside: str = "auto",
    scale: float = 1.0,
    metrics: bool = True,
    source: Optional[str] = None,
    threads: Optional[int] = None,
    spacing: Optional[Offset] = None,
    shrink: bool = True,
    fit: bool = True,
    memory_limit: Optional[str] = None,
) -> Cover:
    """Covers a mesh with few balls: ``ballcover approx`` on arrays.

    ``vertices`` ``(n, 3)`` and ``faces`` ``(m, 3)`` are array-likes (any
    real dtype, any strides; converted to float64 and int64), or pass a
    ``trimesh.Trimesh`` as ``vertices`` alone. The options are the command
    line's, with its defaults:

    - ``offset``: added to every candidate ball's radius; ``"1%"`` of the
      longest bounding-box edge (default) or a length in mesh units
      (``0.002``). Larger offsets allow fewer balls.
    - ``count``: instead of an offset, the smallest offset (within 1%)
      whose result has at most this many balls.
    - ``cover``: ``"vertices"`` (the paper's problem) or ``"surface"`` (each
      triangle inside one ball).
    - ``engine``: ``"rust"``; ``"highs"`` only in a build with HiGHS (this
      package is built without it).
    - ``time_limit``: seconds for all set covers together (default 60);
      when reached the rest is finished greedily and the report says so.
    - ``highs_time_limit``: seconds per HiGHS solve (HiGHS builds only).
    - ``fix_orientation``, ``inside``, ``scale``: as for :func:`check`.
    - ``metrics``: compute the quality figures (surface coverage,
      protrusion, volume ratio; default on, as ``approx``); off is faster.
    - ``spacing``: split every edge longer than this before the poles
      (``"auto"``, the default: with ``cover="surface"`` 1.5 times the
      offset, else off; ``"off"``; or a length or percentage as for
      ``offset``). The report's ``sampling`` says how many points were added.
    - ``shrink``: with ``cover="surface"``, make the balls tighter: each
      shrinks to the parts of the surface no other ball holds, and balls
      that need none are dropped (default ``True``; ``False`` keeps the
      paper's radius and pole, as ``--no-shrink``).
    - ``fit``: with ``shrink``, also move each ball to the inner pole that
      holds its share with the least of it outside (default ``True``;
      ``False`` as ``--no-fit``).
    - ``memory_limit``: refuse, before it starts, a set cover whose
      estimated peak memory is above this (``"8G"``, ``"500M"``, ``"off"``;
      ``None``: ``"auto"``, 90% of the memory available), raising
      :class:`MemoryLimitError` with the offset that would fit.
    - ``source``: the name messages give the mesh (default ``<arrays>``).
    - ``threads``: threads for this call. ``None`` (default): the library's
      shared pool, one thread per core, which one call keeps busy.
      ``threads=1``: a thread of its own, so that several Python threads
      (the GIL is released) each cover a mesh on their own core.

    Returns a :class:`Cover`. The balls passed the library's independent
    check (every vertex covered, every centre inside) before they are
    returned. Raises :class:`MeshError` for a refused mesh (its ``report``
    lists every defect), :class:`SettingsError` for a bad option, and
    :class:`InternalError` for a bug. Warnings (an offset above 100%, a
    surface left bare) are issued as :class:`BallcoverWarning`.
    """
    if offset is not None and count is not None:
        raise SettingsError("offset and count cannot go together: count searches the offset")
    v, f, name = _mesh(vertices, faces, source)
    centers, radii, report, warns = _native.cover(
        v, f, name,
        _option_text(offset, "offset"),
        _count_text(count),
        _choice(cover, "cover"),
        _choice(engine, "engine"),
        _option_text(time_limit, "time_limit"),
        _option_text(highs_time_limit, "highs_time_limit"),
        bool(fix_orientation),
        _choice(inside, "inside"),
        float(scale),
        bool(metrics),
        _threads(threads),
        _option_text(spacing, "spacing"),
        bool(shrink),
        bool(fit),
        _option_text(memory_limit, "memory_limit"),
    )
    _warn(warns)
    return Cover(centers=centers, radii=radii, report=json.loads(report), source=name)


def cover_file(
    path: Union[str, "os.PathLike[str]"],
    *,
    format: Optional[str] = None,
    scale: float = 1.0,
    **options: Any,
) -> Cover:
    """:func:`load` then :func:`cover` (with ``options``): one mesh file,
    as one task of a dataset (see ``recipes/dask_dataset.py``). The result's
    ``source`` is the path."""
    v, f = load(path, scale, format=format)
    options.setdefault("source", str(path))
    return cover(v, f, **options)


#: The columns of :func:`dataset_row` beside ``mesh``, ``error``,
#: ``wall_seconds`` and ``worker``.
ROW_COLUMNS = ["points", "balls", "lower_bound", "greedy", "optimal", "offset", "offset_percent",
               "surface_coverage", "max_protrusion", "seconds"]


def dataset_row(path: Union[str, "os.PathLike[str]"], **options: Any) -> Dict[str, Any]:
    """One mesh file as one row of a dataset's table: :func:`cover_file`
    with ``options``, then :meth:`Cover.row`, plus ``error`` (``None``, or
    why ballcover refused or could not read the file: one broken file does
    not sink a dataset), ``wall_seconds`` (reading and covering) and
    ``worker`` (host and process that ran it). The task function of the
    dataset recipe (``recipes/dask_dataset.py``): being in the package, it
    is importable wherever ballcover is installed, as on every worker."""
    import socket
    import time

    t = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", BallcoverWarning)
            row = cover_file(path, **options).row()
        row["warnings"] = [str(w.message) for w in caught]
        row["error"] = None
    except BallcoverError as e:
        row = {"mesh": str(path), **{c: None for c in ROW_COLUMNS}, "warnings": []}
        row["error"] = f"{type(e).__name__}: {str(e).splitlines()[0]}"
    row["wall_seconds"] = time.perf_counter() - t
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def verify(
    vertices: Any,
    faces: Any,
    centers: Any,
    radii: Any,
    *,
    cover: str = "vertices",
    fix_orientation: bool = False,
    inside: str = "auto",
    scale: float = 1.0,
    source: Optional[str] = None,
    spacing: Optional[float] = None,
) -> Dict[str, Any]:
    """Checks balls against a mesh independently of how they were made, as
    ``ballcover verify --json`` does: every vertex covered (with
    ``cover="surface"``: every triangle inside one ball), every centre
    inside the mesh (ray parity, or the winding number for a mesh on that
    path), and the quality figures. Returns the dict with ``valid``,
    ``coverage``, ``centres_outside``, ``verdict`` and ``quality``.

    ``faces`` may be ``None`` with a ``trimesh.Trimesh`` as ``vertices``.
    With ``cover="surface"``, ``spacing`` (mesh units) is the spacing the
    balls were computed at (a result's ``report["sampling"]["spacing"]``):
    each triangle is cut as that sampling cut it before its parts are
    checked. Raises :class:`BallsError` when ``centers`` is not ``(k, 3)``
    or ``radii`` not ``(k,)``.
    """
    v, f, name = _mesh(vertices, faces, source)
    c, r = _balls(centers, radii)
    text = _native.verify(
        v, f, c, r, name, _choice(cover, "cover"), bool(fix_orientation),
        _choice(inside, "inside"), float(scale),
        None if spacing is None else float(spacing),
    )
    return json.loads(text)


def _balls(centers: Any, radii: Any) -> Tuple[np.ndarray, np.ndarray]:
    c = _points(centers, "centers", BallsError)
    r = _as_array(radii, "radii")
    if r.dtype.kind not in "fiu" or r.ndim != 1 or r.shape[0] != c.shape[0]:
        raise BallsError(
            f"radii: expected shape ({c.shape[0]},) of real numbers (one per centre), "
            f"got {r.shape} of dtype {r.dtype}"
        )
    return c, np.ascontiguousarray(r, dtype=np.float64)


def save(
    path: Union[str, "os.PathLike[str]"],
    centers: Any,
    radii: Any,
    *,
    format: Optional[str] = None,
    link: str = "base_link",
    subdivisions: int = 2,
    _report: Optional[Dict[str, Any]] = None,
) -> None:
    """Writes balls to ``path`` with the command line's writers, whole or
    not at all (an existing file is replaced only once the new one is
    complete).

    ``format`` is one of ``json``, ``txt``, ``csv``, ``sph``, ``yaml``
    (cuRobo's ``collision_spheres``), ``urdf``, ``ply``, ``obj``, ``gltf``,
    ``glb``; ``None`` takes it from the extension. ``link`` names the link
    of YAML and URDF (and the mesh of glTF); ``subdivisions`` is the
    icosphere level of the mesh formats. Raises :class:`SettingsError` for
    an unknown format, :class:`BallsError` for a non-finite ball or a
    negative radius, :class:`WriteError` when the file cannot be written.
    """
    c, r = _balls(centers, radii)
    level = _whole(subdivisions, "subdivisions")
    if level < 0:
        raise SettingsError(f"subdivisions: expected a whole number >= 0, got {subdivisions!r}")
    extra = None if _report is None else json.dumps({"report": _report})
    _native.save(os.fspath(path), c, r, format, str(link), level, extra)


def read_balls(path: Union[str, "os.PathLike[str]"]) -> Tuple[np.ndarray, np.ndarray]:
    """The balls of a ball file, as ``(centers, radii)`` arrays: any format
    ``ballcover verify`` reads (``json``, ``sph``, ``txt``, ``csv``,
    ``yaml``, ``urdf``). Raises :class:`ReadError` with the file and line.
    """
    return _native.read_balls(os.fspath(path))


def _pairs(m: Optional[Mapping[str, Any]], name: str) -> List[Tuple[str, Any]]:
    if m is None:
        return []
    if not isinstance(m, Mapping):
        raise SettingsError(f"{name}: expected a dict of link name to value, got {m!r}")
    return [(str(k), v) for k, v in m.items()]


def robot(
    urdf_path: Union[str, "os.PathLike[str]"],
    *,
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
    geometry: str = "collision",
    offset: Optional[Offset] = None,
    count: Optional[int] = None,
    link_count: Optional[Mapping[str, int]] = None,
    link_offset: Optional[Mapping[str, Offset]] = None,
    skip_link: Iterable[str] = (),
    skip_missing: bool = False,
    package: Optional[Mapping[str, Union[str, "os.PathLike[str]"]]] = None,
    cover: str = "vertices",
    engine: str = "rust",
    time_limit: Optional[float] = None,
    highs_time_limit: Optional[float] = None,
    threads: Optional[int] = None,
) -> RobotCover:
    """Covers every link of a robot (URDF) with balls in the link's own
    frame: ``ballcover robot``, with its options and defaults.

    - ``geometry``: ``"collision"`` (default) or ``"visual"`` elements.
    - ``offset``: ``"1%"`` of each link's longest box edge (default) or a
      length in metres (``0.005``, ``"5mm"``, ``"0.5cm"``).
    - ``count``: a ball budget for the whole robot (one common offset).
    - ``link_count`` / ``link_offset``: per-link overrides, as dicts.
    - ``skip_link``: links left as they are; ``skip_missing``: skip links
      whose mesh file is missing instead of failing.
    - ``package``: where ``package://NAME/...`` leads, as ``{NAME: DIR}``
      (then ``ROS_PACKAGE_PATH`` is searched).
    - ``output``: a folder to write the spherized URDF, cuRobo YAML, SRDF,
      one-ball URDF and ``balls.json`` to (nothing is written otherwise).
    - ``threads``: as for :func:`cover`.

    Returns a :class:`RobotCover`.
    """
    if offset is not None and count is not None:
        raise SettingsError("offset and count cannot go together: count searches the offset")
    if isinstance(skip_link, str):
        skip_link = [skip_link]
    links, report, files, warns = _native.robot(
        str(urdf_path),
        None if output is None else str(output),
        _choice(geometry, "geometry"),
        _option_text(offset, "offset"),
        _count_text(count),
        [(k, _count_text(v)) for k, v in _pairs(link_count, "link_count")],
        [(k, _option_text(v, "link_offset")) for k, v in _pairs(link_offset, "link_offset")],
        [str(s) for s in skip_link],
        bool(skip_missing),
        [(k, str(v)) for k, v in _pairs(package, "package")],
        _choice(cover, "cover"),
        _choice(engine, "engine"),
        _option_text(time_limit, "time_limit"),
        _option_text(highs_time_limit, "highs_time_limit"),
        _threads(threads),
    )
    _warn(warns)
    return RobotCover(
        links={name: Balls(centers=c, radii=r) for name, c, r in links},
        report=json.loads(report),
        files=list(files),
    )

