"""Type stubs of imp4 (docs/python.md documents each name)."""

from os import PathLike
from typing import Any, Iterable, Iterator, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike]
_Vector = Sequence[float]
_Backend = Literal["auto", "cpu", "gpu"]
_View = Literal["slice", "volume"]
_Roots = Literal["sampled", "certified"]
_Trees = Literal["view", "domain"]

__all__ = [
    "CheckError",
    "Frames",
    "InternalError",
    "Picture",
    "Scene",
    "Volume",
    "load",
    "save_gif",
    "widget",
]

class CheckError(Exception):
    diagnostics: list[dict[str, Any]]

class InternalError(RuntimeError): ...

class Picture:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def rgb(self) -> npt.NDArray[np.uint8]: ...
    @property
    def linear(self) -> npt.NDArray[np.float32]: ...
    @property
    def depth(self) -> npt.NDArray[np.float32]: ...
    @property
    def hit(self) -> npt.NDArray[np.bool_]: ...
    @property
    def stats(self) -> dict[str, Any]: ...
    def save(self, path: _Path) -> None: ...
    def _repr_png_(self) -> bytes: ...

class Volume:
    @property
    def depths(self) -> npt.NDArray[np.float32]: ...
    @property
    def rgba(self) -> npt.NDArray[np.uint8]: ...
    @property
    def side(self) -> int: ...
    def __iter__(self) -> Iterator[npt.NDArray[Any]]: ...
    def __len__(self) -> int: ...

class Frames:
    def __iter__(self) -> Frames: ...
    def __next__(self) -> Picture: ...
    def __len__(self) -> int: ...

class Scene:
    def __init__(self, text: str, name: str = "scene.imp4") -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def warnings(self) -> list[dict[str, Any]]: ...
    @property
    def params(self) -> dict[str, dict[str, Any]]: ...
    @property
    def values(self) -> dict[str, float]: ...
    @property
    def camera(self) -> dict[str, Any]: ...
    @camera.setter
    def camera(self, value: Optional[Mapping[str, Any]]) -> None: ...
    def info(self) -> dict[str, Any]: ...
    def set(self, **params: float) -> Scene: ...
    def render(
        self,
        width: Optional[int] = None,
        height: Optional[int] = None,
        *,
        backend: Optional[_Backend] = None,
        view: Optional[_View] = None,
        roots: Optional[_Roots] = None,
        samples: Optional[int] = None,
        tree_depth: Optional[int] = None,
        retina: Optional[int] = None,
        orbit: Optional[Tuple[float, float]] = None,
        opacity: Optional[float] = None,
        depth_cue: Optional[bool] = None,
        trees: Optional[_Trees] = None,
        **params: float,
    ) -> Picture: ...
    def volume(
        self,
        retina: Optional[int] = None,
        *,
        backend: Optional[_Backend] = None,
        roots: Optional[_Roots] = None,
        samples: Optional[int] = None,
        tree_depth: Optional[int] = None,
        **params: float,
    ) -> Volume: ...
    def animate(
        self,
        tracks: Mapping[str, Tuple[float, float]],
        frames: int,
        cyclic: bool = False,
        **kwargs: Any,
    ) -> Frames: ...
    def eval(
        self, points: npt.ArrayLike, *, surface: Optional[str] = None, **params: float
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def enclose(
        self, lo: _Vector, hi: _Vector, *, surface: Optional[str] = None, **params: float
    ) -> Tuple[float, float]: ...

class Controls:
    def __init__(self, scene: Scene) -> None: ...
    def drag(
        self,
        dx: float,
        dy: float,
        *,
        button: Literal["primary", "secondary", "middle"] = "primary",
        shift: bool = False,
        ctrl: bool = False,
        view: _View = "slice",
    ) -> None: ...
    def wheel(self, notches: float) -> None: ...
    def hyperplane(self, steps: float) -> None: ...
    def reset(self) -> None: ...
    @staticmethod
    def preview_size(width: int, height: int, seconds_per_pixel: float) -> Tuple[int, int]: ...
    @property
    def camera(self) -> dict[str, Any]: ...
    @property
    def orbit(self) -> Tuple[float, float]: ...

def load(path: _Path) -> Scene: ...
def save_gif(pictures: Iterable[Picture], path: _Path, fps: float = 30.0) -> None: ...
def widget(scene: Scene, *, width: int = 480, height: int = 360) -> Any: ...
