"""imp4 for Python: implicit 3-manifolds F(x, y, z, w) = 0 in R^4.

A scene is written in the imp4 language (docs/language.md) and checked
when it is loaded; Python drives it: params, the camera, renders as numpy
arrays, volumes, animations and the field itself.

    >>> import imp4
    >>> scene = imp4.load("examples/tiger.imp4")
    >>> picture = scene.render(width=320, height=240)
    >>> picture.rgb.shape
    (240, 320, 3)

Everything is documented in docs/python.md and by help() on each name.
"""

import os
import tempfile

# Mesa's Vulkan drivers look for Wayland when wgpu looks for an adapter and,
# without a desktop session, complain on stderr; imp4 opens no window, so it
# points them at the temporary folder, as the commands do.
os.environ.setdefault("XDG_RUNTIME_DIR", tempfile.gettempdir())

from ._imp4 import (  # noqa: E402
    CheckError,
    Controls,
    Frames,
    InternalError,
    Picture,
    Scene,
    Volume,
    load,
    save_gif,
)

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


def widget(scene, *, width=480, height=360):
    """A Jupyter widget that shows `scene` with a slider per param.

    It renders in the kernel and sends PNG frames: drag to turn the camera
    as the viewer does (left: orbit, or the cube in the volume view; right
    or Shift: turn in 4D; middle or Ctrl: orbit), wheel to zoom. While a
    drag or a slider moves, frames are previews at a reduced size; the
    full-size frame follows when it stops. Needs anywidget
    (`pip install anywidget`), imported only here.
    """
    from .widget import Widget

    return Widget(scene, width=width, height=height)
