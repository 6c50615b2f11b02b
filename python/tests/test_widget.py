"""imp4.widget without a browser: it is made, and a param change or a
drag gives it a new frame (its model state changes)."""

import pytest

import imp4
from conftest import EXAMPLES

pytest.importorskip("anywidget")


def test_a_param_change_and_a_drag_give_new_frames():
    scene = imp4.load(EXAMPLES / "tiger.imp4")
    widget = imp4.widget(scene, width=64, height=48)
    assert widget.params["r"] == {"default": 0.4, "range": [0.1, 0.9]}
    assert widget.frame.startswith(b"\x89PNG") and widget.frames == 1
    first = widget.frame
    widget.values = {"r": 0.7}
    assert widget.frames == 2 and widget.frame != first and widget.error == ""
    assert scene.values["r"] == 0.7
    camera = scene.camera
    widget.dragging = True
    widget._message(widget, {"kind": "drag", "dx": 40, "dy": 0, "button": "primary"}, [])
    assert scene.camera != camera and widget.frames == 4
    widget._message(widget, {"kind": "release"}, [])
    assert widget.frame.startswith(b"\x89PNG") and widget.frames == 5
    widget.values = {"r": 5}
    assert "must be in [0.1, 0.9]" in widget.error and widget.frames == 5
