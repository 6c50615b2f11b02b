"""The notebook widget behind imp4.widget: an anywidget that shows a scene.

The kernel renders and sends PNG frames (the `frame` trait); the browser
shows them, a slider per param and the viewer's drag and wheel controls,
and sends back slider values (the `values` trait) and mouse messages.
While a slider or a drag moves, frames are previews at the reduced size
the viewer picks for its preview budget; the full-size frame follows when
the slider or the mouse is released.
"""

import anywidget
import traitlets

from ._imp4 import Controls

_ESM = r"""
function render({ model, el }) {
  const root = document.createElement("div");
  root.style.display = "flex";
  root.style.gap = "12px";
  root.style.alignItems = "flex-start";
  const img = document.createElement("img");
  img.draggable = false;
  img.style.cursor = "grab";
  img.style.touchAction = "none";
  const show = () => {
    const bytes = model.get("frame");
    if (!bytes || bytes.byteLength === 0) return;
    const url = URL.createObjectURL(new Blob([bytes], { type: "image/png" }));
    img.onload = () => URL.revokeObjectURL(url);
    img.src = url;
    img.style.width = model.get("width") + "px";
    img.style.height = model.get("height") + "px";
  };
  model.on("change:frame", show);
  show();

  const panel = document.createElement("div");
  const message = document.createElement("div");
  message.style.color = "#b00";
  message.style.whiteSpace = "pre-wrap";
  const params = model.get("params");
  for (const [name, param] of Object.entries(params)) {
    const row = document.createElement("label");
    row.style.display = "block";
    const input = document.createElement("input");
    const value = model.get("values")[name];
    const shown = document.createElement("span");
    shown.textContent = " " + name + " = " + value.toPrecision(4);
    if (param.range) {
      input.type = "range";
      input.min = param.range[0];
      input.max = param.range[1];
      input.step = (param.range[1] - param.range[0]) / 1000 || 1;
    } else {
      input.type = "number";
      input.step = "any";
    }
    input.value = value;
    const send = (dragging) => {
      const x = parseFloat(input.value);
      if (!Number.isFinite(x)) return;
      shown.textContent = " " + name + " = " + x.toPrecision(4);
      model.set("values", { ...model.get("values"), [name]: x });
      model.set("dragging", dragging);
      model.save_changes();
    };
    input.addEventListener("input", () => send(true));
    input.addEventListener("change", () => send(false));
    row.appendChild(input);
    row.appendChild(shown);
    panel.appendChild(row);
  }
  panel.appendChild(message);
  model.on("change:error", () => { message.textContent = model.get("error"); });

  let last = null;
  const button = (buttons) => (buttons & 2 ? "secondary" : buttons & 4 ? "middle" : "primary");
  img.addEventListener("pointerdown", (e) => {
    last = [e.clientX, e.clientY];
    img.setPointerCapture(e.pointerId);
    img.style.cursor = "grabbing";
    e.preventDefault();
  });
  img.addEventListener("pointermove", (e) => {
    if (!last) return;
    const [dx, dy] = [e.clientX - last[0], e.clientY - last[1]];
    last = [e.clientX, e.clientY];
    model.send({ kind: "drag", dx, dy, button: button(e.buttons), shift: e.shiftKey, ctrl: e.ctrlKey || e.metaKey });
  });
  const release = () => {
    if (!last) return;
    last = null;
    img.style.cursor = "grab";
    model.send({ kind: "release" });
  };
  img.addEventListener("pointerup", release);
  img.addEventListener("pointercancel", release);
  img.addEventListener("contextmenu", (e) => e.preventDefault());
  img.addEventListener("wheel", (e) => {
    e.preventDefault();
    model.send({ kind: "wheel", notches: -e.deltaY / 100 });
  });
  root.appendChild(img);
  root.appendChild(panel);
  el.appendChild(root);
}
export default { render };
"""


class Widget(anywidget.AnyWidget):
    """A scene in a notebook: its picture, a slider per param, drag controls.

    Traits synced with the browser: `frame` (the PNG shown), `params` (each
    param's default and range), `values` (the params' values: assign to
    change them), `dragging` (a preview is wanted), `width` and `height`
    (the full frame's size), `view` ("slice" or "volume"), `error` (why
    the last frame could not be drawn, or ""). `frames` counts the frames
    rendered.
    """

    _esm = _ESM
    frame = traitlets.Bytes(b"").tag(sync=True)
    params = traitlets.Dict().tag(sync=True)
    values = traitlets.Dict().tag(sync=True)
    dragging = traitlets.Bool(False).tag(sync=True)
    width = traitlets.Int(480).tag(sync=True)
    height = traitlets.Int(360).tag(sync=True)
    view = traitlets.Unicode("slice").tag(sync=True)
    error = traitlets.Unicode("").tag(sync=True)
    frames = traitlets.Int(0)

    def __init__(self, scene, *, width=480, height=360, backend="auto"):
        """Shows `scene` at width x height pixels, rendered on `backend`."""
        info = scene.info()
        super().__init__(width=width, height=height, view=info["render"]["view"])
        self.scene = scene
        self.backend = backend
        self.controls = Controls(scene)
        self._seconds_per_pixel = None
        self.params = {
            name: {
                "default": p["default"],
                "range": list(p["range"]) if p["range"] else None,
            }
            for name, p in scene.params.items()
        }
        self.values = dict(scene.values)
        self.observe(self._changed, names=["values", "dragging", "width", "height", "view"])
        self.on_msg(self._message)
        self.draw()

    def _changed(self, change):
        self.draw(preview=self.dragging)

    def _message(self, widget, content, buffers):
        kind = content.get("kind")
        if kind == "drag":
            self.controls.drag(
                float(content.get("dx", 0.0)),
                float(content.get("dy", 0.0)),
                button=str(content.get("button", "primary")),
                shift=bool(content.get("shift", False)),
                ctrl=bool(content.get("ctrl", False)),
                view=self.view,
            )
            self.draw(preview=True)
        elif kind == "release":
            self.draw()
        elif kind == "wheel":
            self.controls.wheel(float(content.get("notches", 0.0)))
            self.draw()

    def draw(self, preview=False):
        """Renders the frame for the values and camera now: a preview at
        the viewer's reduced size when `preview`, else the full size."""
        try:
            self.scene.set(**self.values)
            self.scene.camera = self.controls.camera
            width, height = self.width, self.height
            if preview and self._seconds_per_pixel is not None:
                width, height = Controls.preview_size(width, height, self._seconds_per_pixel)
            keywords = {"view": self.view, "backend": self.backend, "trees": "domain"}
            if self.view == "volume":
                keywords["orbit"] = self.controls.orbit
            picture = self.scene.render(width, height, **keywords)
        except (ValueError, TypeError, RuntimeError) as error:
            self.error = str(error)
            return
        if not preview:
            seconds = picture.stats["render_seconds"]
            self._seconds_per_pixel = seconds / max(1, width * height)
        self.error = ""
        self.frame = picture._repr_png_()
        self.frames += 1
