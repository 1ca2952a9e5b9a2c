"""Type stubs of the compiled module ``ballcover._native`` (private: the
public API is in ``ballcover/__init__.py``). Options arrive as the command
line's texts and go through the library's parsers."""

from typing import List, Optional, Tuple

import numpy as np
import numpy.typing as npt

def version() -> str: ...
def load(
    path: str, format: Optional[str], scale: float
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...
def check(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    source: str,
    fix_orientation: bool,
    inside: str,
    scale: float,
    self_intersections: bool,
) -> str: ...
def cover(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    source: str,
    offset: Optional[str],
    count: Optional[str],
    cover: str,
    engine: str,
    time_limit: Optional[str],
    highs_time_limit: Optional[str],
    fix_orientation: bool,
    inside: str,
    scale: float,
    metrics: bool,
    threads: Optional[int],
    spacing: Optional[str],
    shrink: bool,
    fit: bool,
    memory_limit: Optional[str],
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], str, List[str]]: ...
def verify(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    centers: npt.NDArray[np.float64],
    radii: npt.NDArray[np.float64],
    source: str,
    cover: str,
    fix_orientation: bool,
    inside: str,
    scale: float,
    spacing: Optional[float],
) -> str: ...
def robot(
    urdf: str,
    output: Optional[str],
    geometry: str,
    offset: Optional[str],
    count: Optional[str],
    link_count: List[Tuple[str, str]],
    link_offset: List[Tuple[str, str]],
    skip_link: List[str],
    skip_missing: bool,
    package: List[Tuple[str, str]],
    cover: str,
    engine: str,
    time_limit: Optional[str],
    highs_time_limit: Optional[str],
    threads: Optional[int],
) -> Tuple[
    List[Tuple[str, npt.NDArray[np.float64], npt.NDArray[np.float64]]], str, List[str], List[str]
]: ...
def save(
    path: str,
    centers: np.ndarray,
    radii: np.ndarray,
    format: Optional[str],
    link: str,
    subdivisions: int,
    extra: Optional[str],
) -> None: ...
def read_balls(path: str) -> Tuple[np.ndarray, np.ndarray]: ...
