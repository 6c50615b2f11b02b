"""The API's shapes, dtypes and errors, which a user checks by hand."""

import math
import threading
import _thread

import numpy as np
import pytest

import imp4
from conftest import EXAMPLES

BALL = """
param r = 0.5 in [0.1, 1];
surface ball {
    f(x, y, z, w) = x^2 + y^2 + z^2 + w^2 - r^2;
    domain = box(-1, 1);
}
camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); fov = 40deg; }
light point { position = (3, 3, 3, 0); }
"""


@pytest.fixture
def ball():
    return imp4.Scene(BALL, name="ball.imp4")


def test_a_picture_s_arrays(ball):
    picture = ball.render(40, 30, backend="cpu")
    assert (picture.width, picture.height) == (40, 30)
    assert picture.rgb.dtype == np.uint8 and picture.rgb.shape == (30, 40, 3)
    assert picture.linear.dtype == np.float32 and picture.linear.shape == (30, 40, 3)
    assert picture.depth.dtype == np.float32 and picture.depth.shape == (30, 40)
    assert picture.hit.dtype == np.bool_ and picture.hit.shape == (30, 40)
    assert np.array_equal(picture.hit, np.isfinite(picture.depth))
    assert np.isinf(picture.depth[0, 0]) and picture.hit[15, 20]
    # The ball of radius 0.5 seen from 4 away: its nearest point is at
    # 3.5, and no ray meets it nearer.
    assert abs(picture.depth.min() - 3.5) < 0.01 and picture.depth.min() >= 3.5 - 1e-4
    assert picture._repr_png_().startswith(b"\x89PNG\r\n\x1a\n")
    stats = picture.stats
    assert stats["cpu"]["rays"] == 40 * 30 and stats["cpu"]["hits"] == picture.hit.sum()
    assert stats["backend"].startswith("CPU") and stats["gpu"] is None
    assert stats["trees"]["ball"]["depth"] == 5


def test_params_set_and_values(ball):
    assert ball.params == {"r": {"default": 0.5, "range": (0.1, 1.0)}}
    assert ball.set(r=0.8) is ball
    assert ball.values == {"r": 0.8}
    small = ball.render(40, 30, backend="cpu", r=0.2).hit.sum()
    large = ball.render(40, 30, backend="cpu").hit.sum()
    assert small < large
    with pytest.raises(ValueError, match=r"`r` must be in \[0.1, 1\]; this is 2"):
        ball.set(r=2)
    with pytest.raises(ValueError, match="unknown param `q`; known params: r"):
        ball.render(10, 10, q=1)
    with pytest.raises(TypeError, match="`r` must be a number, not str"):
        ball.set(r="big")


def test_bad_keywords_are_refused_with_the_checker_s_words(ball):
    with pytest.raises(ValueError, match=r"width must be in \[1, 16384\]; this is 0"):
        ball.render(0, 10)
    with pytest.raises(ValueError, match=r"height must be in \[1, 16384\]; this is 100000"):
        ball.render(10, 100_000)
    with pytest.raises(TypeError, match="width must be a whole number; this is 1.5"):
        ball.render(1.5, 10)
    with pytest.raises(TypeError, match="width must be a whole number, not bool"):
        ball.render(True, 10)
    with pytest.raises(ValueError, match="unknown roots `fast`; one of `sampled`, `certified`"):
        ball.render(10, 10, roots="fast")
    with pytest.raises(ValueError, match=r"samples must be in \[1, 100000\]; this is 0"):
        ball.render(10, 10, samples=0)
    with pytest.raises(ValueError, match=r"retina must be in \[1, 512\]; this is 513"):
        ball.volume(retina=513)
    with pytest.raises(ValueError, match=r"the orbit's pitch must be in \(-90, 90\) degrees"):
        ball.render(10, 10, view="volume", orbit=(0, 90))
    with pytest.raises(ValueError, match=r"opacity must be in \[0, 1\]; this is 2"):
        ball.render(10, 10, opacity=2)
    with pytest.raises(ValueError, match="unknown backend `metal`"):
        ball.render(10, 10, backend="metal")


def test_eval_checks_its_array(ball):
    values, gradients = ball.eval(np.array([[0.5, 0, 0, 0], [0, 0, 0, 0]]))
    assert values.dtype == np.float64 and list(values) == [0.0, -0.25]
    assert gradients.tolist() == [[1.0, 0, 0, 0], [0, 0, 0, 0]]
    assert ball.eval([[1, 1, 1, 1]], r=1)[0].tolist() == [3.0]
    with pytest.raises(ValueError, match=r"points must have shape \(M, 4\)"):
        ball.eval(np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"points must have shape \(M, 4\)"):
        ball.eval(np.zeros(4))
    with pytest.raises(TypeError, match="dtype complex128"):
        ball.eval(np.zeros((2, 4), dtype=complex))
    with pytest.raises(TypeError, match="real numbers"):
        ball.eval([["a", "b", "c", "d"]])
    with pytest.raises(ValueError, match="finite"):
        ball.eval([[math.nan, 0, 0, 0]])
    lower, upper = ball.enclose((0, 0, 0, 0), (1, 1, 1, 1))
    assert lower <= -0.25 and upper >= 3.75
    with pytest.raises(ValueError, match=r"the box's side y is \[1, 0\]"):
        ball.enclose((0, 1, 0, 0), (1, 0, 1, 1))
    with pytest.raises(ValueError, match="4 numbers"):
        ball.enclose((0, 0, 0), (1, 1, 1))
    with pytest.raises(ValueError, match="no surface `cube`; the scene has ball"):
        ball.eval([[0, 0, 0, 0]], surface="cube")


def test_the_camera_reads_and_writes_as_a_dict(ball):
    camera = ball.camera
    assert camera["from"] == (0, 0, 0, 4) and camera["projection"] == "perspective"
    assert abs(camera["fov"] - 40) < 1e-12
    # 41 x 31: pixel (15, 20) is the centre, its ray the view direction.
    before = ball.render(41, 31, backend="cpu")
    assert abs(before.depth[15, 20] - 3.5) < 1e-4
    ball.camera = {"from": (0, 0, 0, 8)}
    assert ball.camera["from"] == (0, 0, 0, 8) and ball.camera["to"] == (0, 0, 0, 0)
    farther = ball.render(41, 31, backend="cpu")
    assert farther.hit.sum() < before.hit.sum()
    assert abs(farther.depth[15, 20] - 7.5) < 1e-4
    ball.camera = {"projection": "orthographic", "height": 2.0}
    assert "fov" not in ball.camera and ball.camera["height"] == 2.0
    with pytest.raises(ValueError, match="the camera's `from` and `to` are the same point"):
        ball.camera = {"from": (0, 0, 0, 0)}
    with pytest.raises(ValueError, match=r"fov must be in \(0, 180\) degrees"):
        ball.camera = {"projection": "perspective", "fov": 180}
    with pytest.raises(ValueError, match="the camera has no key `eye`"):
        ball.camera = {"eye": (1, 2, 3, 4)}
    ball.camera = None
    assert ball.camera == camera


def test_check_errors_and_unreadable_files(tmp_path):
    with pytest.raises(imp4.CheckError) as caught:
        imp4.Scene("surface s { f(x, y, z, w) = x + nope; domain = box(-1, 1); }", name="bad.imp4")
    (diagnostic,) = [d for d in caught.value.diagnostics if "nope" in d["message"]]
    assert diagnostic["file"] == "bad.imp4" and diagnostic["severity"] == "error"
    assert diagnostic["line"] == 1 and "bad.imp4:1:" in str(caught.value)
    with pytest.raises(imp4.CheckError, match="is a library"):
        imp4.Scene("fn f(x: float) -> float { x }", name="lib.imp4")
    with pytest.raises(FileNotFoundError, match="cannot read"):
        imp4.load(tmp_path / "missing.imp4")
    assert issubclass(imp4.CheckError, Exception)
    assert issubclass(imp4.InternalError, RuntimeError)


def test_imports_resolve_relative_to_the_file(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "ring.imp4").write_text("fn ring(a: float) -> float { a - 1 }\n")
    scene = tmp_path / "scene.imp4"
    scene.write_text('import "./lib/ring";\n' + BALL.replace("- r^2", "- r^2 + ring(1)"))
    assert imp4.load(scene).eval([[0.5, 0, 0, 0]])[0].tolist() == [0.0]


def test_text_imports_only_the_standard_library():
    assert imp4.Scene('import "shapes";\n' + BALL).params["r"]["default"] == 0.5
    with pytest.raises(imp4.CheckError) as caught:
        imp4.Scene('import "./ring";\n' + BALL, name="text.imp4")
    (diagnostic,) = caught.value.diagnostics
    assert diagnostic["message"] == "cannot import `./ring`"
    assert diagnostic["hint"].startswith("a scene given as text imports only the standard library")


def test_a_picture_saves_as_png_exr_or_pfm_only(ball, tmp_path):
    picture = ball.render(8, 6, backend="cpu")
    picture.save(tmp_path / "a.PNG")
    assert (tmp_path / "a.PNG").read_bytes() == picture._repr_png_()
    picture.save(tmp_path / "a.exr")
    assert (tmp_path / "a.exr").read_bytes()[:4] == b"\x76\x2f\x31\x01"  # OpenEXR's magic
    with pytest.raises(ValueError, match=r"\.png, \.exr or \.pfm"):
        picture.save(tmp_path / "a.jpg")
    with pytest.raises(OSError, match="cannot write"):
        picture.save(tmp_path / "no" / "such" / "a.png")


def test_save_gif_checks_its_input(ball, tmp_path):
    frames = list(ball.animate({"r": (0.2, 0.9)}, frames=2, width=10, height=8, backend="cpu"))
    with pytest.raises(ValueError, match=r"fps must be in \[0.01, 50\]; this is 60"):
        imp4.save_gif(frames, tmp_path / "a.gif", fps=60)
    with pytest.raises(ValueError, match="there are no pictures"):
        imp4.save_gif([], tmp_path / "a.gif")
    with pytest.raises(TypeError, match="save_gif takes Pictures, not int"):
        imp4.save_gif([1], tmp_path / "a.gif")
    other = ball.render(12, 8, backend="cpu")
    with pytest.raises(ValueError, match="of one size"):
        imp4.save_gif([frames[0], other], tmp_path / "a.gif")
    assert not (tmp_path / "a.gif").exists()
    with pytest.raises(ValueError, match="`r` is animated and also given"):
        ball.animate({"r": (0.2, 0.9)}, frames=2, r=0.3)
    with pytest.raises(ValueError, match=r"`r` must be in \[0.1, 1\]"):
        ball.animate({"r": (0, 0.9)}, frames=2)


def test_ctrl_c_raises_keyboard_interrupt_from_a_render(ball):
    # The interrupt comes while the rows are cast; the render unwinds from
    # the rows under way (docs/python.md says how far that is).
    timer = threading.Timer(0.2, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ball.render(100, 1000, backend="cpu", samples=50, tree_depth=0)
    finally:
        timer.cancel()
    # The scene still renders.
    assert ball.render(8, 6, backend="cpu").hit.any()


def test_help_and_docstrings():
    for name in imp4.__all__:
        assert getattr(imp4, name).__doc__, name
    for method in ["render", "volume", "animate", "eval", "enclose", "set", "info"]:
        assert getattr(imp4.Scene, method).__doc__, method
    assert "tree_depth" in imp4.Scene.render.__text_signature__
