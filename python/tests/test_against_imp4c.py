"""The module gives what the commands give: imp4c's PNG, PFM, NRRD
volumes, animation frames and GIF byte for byte on the CPU backend;
imp4 eval's numbers, imp4 info's object, imp4 check's diagnostics."""

import json
import os

import numpy as np
import pytest
from PIL import Image

import imp4
from conftest import EXAMPLES
from formats import read_nrrd, read_pfm

STILLS = [
    ("tiger.imp4", {}, []),
    ("tiger_turn.imp4", {"turn": 1.25}, ["--set", "turn=1.25"]),
    ("hypersphere.imp4", {"shift": 0.5}, ["--set", "shift=0.5", "--roots", "certified"]),
    ("csg.imp4", {}, ["--samples", "48", "--tree-depth", "3"]),
]


def keywords(flags):
    """imp4c's --roots, --samples and --tree-depth flags as keywords."""
    names = {"--roots": "roots", "--samples": "samples", "--tree-depth": "tree_depth"}
    out = {}
    for flag, value in zip(flags[::2], flags[1::2]):
        if flag in names:
            out[names[flag]] = value if flag == "--roots" else int(value)
    return out


@pytest.mark.parametrize("name,params,flags", STILLS)
def test_render_is_imp4c_s_png_and_pfm_byte_for_byte(tmp_path, imp4c, name, params, flags):
    png, pfm = tmp_path / "imp4c.png", tmp_path / "imp4c.pfm"
    size = ["--width", 64, "--height", 48, "--backend", "cpu"]
    imp4c(EXAMPLES / name, "-o", png, "--depth", pfm, *size, *flags)
    scene = imp4.load(EXAMPLES / name)
    picture = scene.render(64, 48, backend="cpu", **keywords(flags), **params)
    picture.save(tmp_path / "module.png")
    picture.save(tmp_path / "module.pfm")
    assert (tmp_path / "module.png").read_bytes() == png.read_bytes()
    assert (tmp_path / "module.pfm").read_bytes() == pfm.read_bytes()
    assert np.array_equal(picture.rgb, np.asarray(Image.open(png).convert("RGB")))
    assert np.array_equal(picture.depth, read_pfm(pfm))
    assert np.array_equal(picture.hit, np.isfinite(read_pfm(pfm)))
    assert picture._repr_png_() == png.read_bytes()


def test_render_on_the_gpu_is_imp4c_s_on_the_gpu(tmp_path, imp4c):
    scene = imp4.load(EXAMPLES / "tiger.imp4")
    try:
        picture = scene.render(64, 48, backend="gpu")
    except RuntimeError as error:
        if os.environ.get("IMP4_REQUIRE_GPU"):
            raise
        pytest.skip(f"no GPU: {error}")
    assert picture.stats["gpu"] is not None and picture.stats["cpu"] is None
    png = tmp_path / "imp4c.png"
    imp4c(EXAMPLES / "tiger.imp4", "-o", png, "--width", 64, "--height", 48, "--backend", "gpu")
    picture.save(tmp_path / "module.png")
    assert (tmp_path / "module.png").read_bytes() == png.read_bytes()


def test_the_volume_view_is_imp4c_s_too(tmp_path, imp4c):
    png = tmp_path / "imp4c.png"
    flags = ["--view", "volume", "--retina", 24, "--orbit", "40,25", "--opacity", 0.5]
    imp4c(EXAMPLES / "tiger.imp4", "-o", png, "--width", 80, "--height", 60, "--backend", "cpu", *flags)
    scene = imp4.load(EXAMPLES / "tiger.imp4")
    picture = scene.render(80, 60, backend="cpu", view="volume", retina=24, orbit=(40, 25), opacity=0.5)
    picture.save(tmp_path / "module.png")
    assert (tmp_path / "module.png").read_bytes() == png.read_bytes()
    # The cached engine composites another orbit as a new engine would.
    again = scene.render(80, 60, backend="cpu", view="volume", retina=24, orbit=(-70, 10), opacity=0.5)
    imp4c(EXAMPLES / "tiger.imp4", "-o", png, "--width", 80, "--height", 60, "--backend", "cpu",
          "--view", "volume", "--retina", 24, "--orbit", "-70,10", "--opacity", 0.5)
    again.save(tmp_path / "again.png")
    assert (tmp_path / "again.png").read_bytes() == png.read_bytes()
    # Left out, the orbit is the scene's own again.
    own = scene.render(80, 60, backend="cpu", view="volume", retina=24, opacity=0.5)
    imp4c(EXAMPLES / "tiger.imp4", "-o", png, "--width", 80, "--height", 60, "--backend", "cpu",
          "--view", "volume", "--retina", 24, "--opacity", 0.5)
    own.save(tmp_path / "own.png")
    assert (tmp_path / "own.png").read_bytes() == png.read_bytes()


def test_volume_is_imp4c_s_nrrd_volumes(tmp_path, imp4c):
    depths_file, rgba_file = tmp_path / "t.nrrd", tmp_path / "rgba.nrrd"
    imp4c(EXAMPLES / "tiger.imp4", "-o", tmp_path / "x.png", "--width", 8, "--height", 8,
          "--backend", "cpu", "--retina", 20, "--volume", depths_file, "--volume-rgba", rgba_file,
          "--set", "r=0.5")
    volume = imp4.load(EXAMPLES / "tiger.imp4").volume(retina=20, backend="cpu", r=0.5)
    depths, rgba = volume
    assert depths.dtype == np.float32 and depths.shape == (20, 20, 20)
    assert rgba.dtype == np.uint8 and rgba.shape == (20, 20, 20, 4)
    fields, expected = read_nrrd(depths_file)
    assert fields["sizes"] == "20 20 20"
    assert np.array_equal(depths, expected)
    assert np.isinf(depths).any() and np.isfinite(depths).any()
    _, expected_rgba = read_nrrd(rgba_file)
    assert np.array_equal(rgba, expected_rgba)
    assert np.array_equal(rgba[..., 3] == 255, np.isfinite(depths))


def test_animation_frames_and_gif_are_imp4c_s(tmp_path, imp4c):
    common = ["--width", 40, "--height", 30, "--backend", "cpu"]
    imp4c(EXAMPLES / "tiger.imp4", "--animate", "r=0.2..0.6", "--frames", 3,
          "-o", tmp_path / "f-%d.png", *common)
    imp4c(EXAMPLES / "tiger.imp4", "--animate", "r=0.2..0.6", "--frames", 3, "--fps", 10,
          "-o", tmp_path / "imp4c.gif", *common)
    scene = imp4.load(EXAMPLES / "tiger.imp4")
    frames = scene.animate({"r": (0.2, 0.6)}, frames=3, width=40, height=30, backend="cpu")
    assert len(frames) == 3
    pictures = list(frames)
    for k, picture in enumerate(pictures):
        picture.save(tmp_path / f"m-{k}.png")
        assert (tmp_path / f"m-{k}.png").read_bytes() == (tmp_path / f"f-{k}.png").read_bytes(), k
    imp4.save_gif(pictures, tmp_path / "module.gif", fps=10)
    assert (tmp_path / "module.gif").read_bytes() == (tmp_path / "imp4c.gif").read_bytes()


def test_eval_and_enclose_are_imp4_eval_s(imp4_cli):
    scene = imp4.load(EXAMPLES / "tiger.imp4")
    points = np.array([[0.3, -1.2, 0.5, 0.25], [1.0, 0.0, 0.0, 1.0], [-0.7, 0.1, 1.9, -1.3]])
    values, gradients = scene.eval(points, r=0.3)
    assert values.shape == (3,) and gradients.shape == (3, 4)
    for point, value, gradient in zip(points, values, gradients):
        out = imp4_cli("eval", EXAMPLES / "tiger.imp4", "--json", "--set", "r=0.3",
                   "--point", ",".join(repr(float(x)) for x in point))
        assert out.returncode == 0, out.stderr
        expected = json.loads(out.stdout)
        assert value == expected["value"]
        assert list(gradient) == expected["gradient"]
    lower, upper = scene.enclose((0, 0, 0, 0), (0.5, 0.25, 1, 1), surface="ball")
    out = imp4_cli("eval", EXAMPLES / "tiger.imp4", "--json", "--surface", "ball",
               "--box", "0,0.5,0,0.25,0,1,0,1")
    assert json.loads(out.stdout) == {"lower": lower, "upper": upper}


def test_info_is_imp4_info_json(imp4_cli):
    path = EXAMPLES / "tiger_turn.imp4"
    out = imp4_cli("info", path, "--json")
    assert imp4.load(path).info() == json.loads(out.stdout)


def test_check_errors_carry_imp4_check_s_diagnostics(tmp_path, imp4_cli):
    bad = tmp_path / "bad.imp4"
    bad.write_text(
        'import "shapes";\nparam r = 2 in [0, 1];\n'
        "surface s { f(x, y, z, w) = x^2 + y^2 + z^2 + w^2 - r^2 + q; domain = box(-2, 2); }\n"
    )
    with pytest.raises(imp4.CheckError) as caught:
        imp4.load(bad)
    out = imp4_cli("check", bad, "--format", "json")
    assert out.returncode == 1
    assert caught.value.diagnostics == json.loads(out.stdout)
    assert len(caught.value.diagnostics) >= 2
    human = imp4_cli("check", bad).stdout
    assert human.startswith(str(caught.value)), (human, str(caught.value))
    with pytest.raises(imp4.CheckError) as from_text:
        imp4.Scene(bad.read_text(), name=str(bad))
    assert from_text.value.diagnostics == caught.value.diagnostics


def test_exposure_and_exr_are_imp4c_s(tmp_path, imp4c):
    # A setting without a named keyword of its own comes from the settings
    # table all the same, and an EXR is imp4c's file, byte for byte.
    exr = tmp_path / "imp4c.exr"
    imp4c(EXAMPLES / "hypersphere.imp4", "-o", exr, "--width", 40, "--height", 30,
          "--backend", "cpu", "--exposure", 1.5)
    picture = imp4.load(EXAMPLES / "hypersphere.imp4").render(40, 30, backend="cpu", exposure=1.5)
    picture.save(tmp_path / "module.exr")
    assert (tmp_path / "module.exr").read_bytes() == exr.read_bytes()
    with pytest.raises(ValueError, match=r"exposure must be in \[-16, 16\]; this is 17"):
        imp4.load(EXAMPLES / "hypersphere.imp4").render(4, 3, exposure=17)
