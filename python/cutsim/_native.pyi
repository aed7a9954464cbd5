"""Type stubs of cutsim's extension module (re-exported by the cutsim package)."""

import os
from typing import Any, Iterable, Optional, Protocol, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "Error",
    "MeshError",
    "CutError",
    "RobotError",
    "MeshWarning",
    "Solid",
    "Plane",
    "Loop",
    "Cut",
    "load",
    "halving_plane",
    "cut",
    "evaluate",
    "evaluate_many",
    "__version__",
]

class _HasMesh(Protocol):
    """Anything with .vertices (n×3) and .faces (m×3): a trimesh.Trimesh, a cutsim.Solid."""

    @property
    def vertices(self) -> npt.ArrayLike: ...
    @property
    def faces(self) -> npt.ArrayLike: ...

_Vertices = Union[npt.ArrayLike, _HasMesh]
_PathLike = Union[str, "os.PathLike[str]"]
_Half = Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]

class Error(Exception):
    """Base class of cutsim's errors."""

    row: dict[str, Any]
    """With evaluate(): the object's row (status "error"), as evaluate_many would return it."""

class MeshError(Error):
    """The mesh does not bound a solid cutsim can repair, or its file cannot be read."""

class CutError(Error):
    """No closed cut: the plane misses the object, or no halving plane gives a closed section."""

class RobotError(Error):
    """The needle path, the placement or the robot's plan failed."""

class MeshWarning(UserWarning):
    """A repair or a suspicion about the mesh."""

@final
class Solid:
    """A solid as cutsim's eval prepares it: welded, repaired, outward; in the input's units, a
    file turned z-up. It stays prepared: cut(solid, plane) and halving_plane(solid) skip the repair."""

    def __new__(cls, vertices: _Vertices, faces: Optional[npt.ArrayLike] = None) -> Solid: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def faces(self) -> npt.NDArray[np.int64]: ...
    @property
    def up(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def shells(self) -> int: ...
    @property
    def closed(self) -> bool: ...
    @property
    def repaired(self) -> bool: ...
    @property
    def volume(self) -> float: ...

@final
class Plane:
    """A plane normal·x = offset: a halving plane found, or one to cut along."""

    def __new__(cls, normal: Sequence[float], offset: float) -> Plane: ...
    @property
    def normal(self) -> npt.NDArray[np.float64]: ...
    @property
    def offset(self) -> float: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def re_v_pct(self) -> float: ...

@final
class Loop:
    """One closed loop of the section."""

    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def kind(self) -> str:
        """"outer", "hole" or "inside"."""
    @property
    def solid(self) -> int: ...

@final
class Cut:
    """Two closed halves and their section, in the input's coordinates."""

    @property
    def above(self) -> _Half: ...
    @property
    def below(self) -> _Half: ...
    @property
    def loops(self) -> list[Loop]: ...
    @property
    def plane(self) -> Plane: ...
    @property
    def retries(self) -> int: ...
    @property
    def cap_area(self) -> float: ...
    @property
    def volume(self) -> float: ...
    @property
    def volume_above(self) -> float: ...
    @property
    def volume_below(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...

def load(path: _PathLike, up: Optional[str] = None) -> Solid:
    """Read a mesh file and repair it as `cutsim eval` does, turned z-up."""

def halving_plane(
    vertices: _Vertices,
    faces: Optional[npt.ArrayLike] = None,
    method: str = "exact",
    seed: Optional[int] = None,
) -> Plane:
    """The plane that halves the solid's volume ("exact", "box" or "normal:x,y,z"; the robot's
    choice, "robot", is evaluate(..., plane="robot")'s)."""

def cut(
    vertices: _Vertices,
    faces: Optional[npt.ArrayLike] = None,
    plane: Union[Plane, Tuple[Sequence[float], float], None] = None,
) -> Cut:
    """Split the solid into two closed halves along `plane`, or its exact halving plane."""

def evaluate(
    source: Union[_PathLike, _Vertices, Tuple[npt.ArrayLike, npt.ArrayLike]],
    *,
    name: Optional[str] = None,
    **settings: Any,
) -> dict[str, Any]:
    """One object's row of metrics.json; the settings are eval's long flags with _ for -."""

def evaluate_many(
    paths: Union[_PathLike, Iterable[_PathLike]],
    jobs: Optional[int] = None,
    *,
    progress: bool = True,
    **settings: Any,
) -> list[dict[str, Any]]:
    """The rows `cutsim eval PATHS...` writes, in its order; failed objects are error rows, and
    files in the directories that are not meshes are named in a UserWarning."""
