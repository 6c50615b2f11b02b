"""Writes docs/python.md from the installed imp4's docstrings.

    python python/gen_docs.py > docs/python.md

python/tests/test_docs.py checks that the committed file is what this
prints, so the page and the docstrings stay in step.
"""

import inspect
import pathlib
import sys

# The installed imp4, not the sources beside this script.
HERE = pathlib.Path(__file__).resolve().parent
sys.path = [p for p in sys.path if pathlib.Path(p or ".").resolve() != HERE]

import imp4  # noqa: E402

INTRO = """# imp4 for Python

`pip install ./python` builds and installs the `imp4` module (it needs Rust
and a C compiler; the wheel is abi3, for CPython 3.9 and later, and numpy
is its one run-time dependency). A scene is written in the imp4 language
(docs/language.md) and checked when it is loaded; Python drives it: its
params, its camera, renders as numpy arrays, volumes, animations and the
field itself. Every picture is imp4c's, byte for byte on the CPU backend
(python/tests checks it against the commands).

```python
import imp4

scene = imp4.load("examples/tiger.imp4")
picture = scene.render(320, 240, r=0.3)   # a Picture; r is a param
picture.save("tiger.png")                  # what imp4c --set r=0.3 writes
depths, rgba = scene.volume(retina=64)     # the volume view's retina
values, gradients = scene.eval([[1, 0, 1, 0]])
```

Bad arguments raise `ValueError` (out of range, an unknown keyword, param
or word) or `TypeError` (not a number, not a whole number, a wrong
dtype), worded as the checker words the same setting: `width must be in
[1, 16384]; this is 0`. A scene with errors raises `CheckError`; a bug in
imp4 raises `InternalError` ("please report it"), never a crash. Checks,
tree builds and renders run without the GIL. Ctrl-C raises
`KeyboardInterrupt` from a render within a row's time on the CPU (the
engine casts no row after it: it returned at 0.52 s for an interrupt at
0.5 s into a 300x300 render of the tiger that takes 3.8 s on the 2-core
VM, `python benches/python_interrupt.py`), or a tile's on the GPU.

This page is generated from the docstrings by `python/gen_docs.py`.
"""


def entry(name, obj, level):
    signature = getattr(obj, "__text_signature__", None)
    if signature is None and callable(obj) and not inspect.isclass(obj):
        try:
            signature = str(inspect.signature(obj))
        except (TypeError, ValueError):
            signature = None
    heading = "#" * level
    shown = name + (signature.replace("$self, ", "").replace("($self)", "()") if signature else "")
    text = inspect.cleandoc(obj.__doc__ or "")
    return f"{heading} `{shown}`\n\n{text}\n"


def members(cls):
    # By name: the extension's attribute order differs from run to run.
    for name, member in sorted(vars(cls).items(), key=lambda item: item[0].lstrip("_")):
        if name.startswith("_") and name != "_repr_png_":
            continue
        yield name, member


def main():
    parts = [INTRO]
    for name in imp4.__all__:
        obj = getattr(imp4, name)
        parts.append(entry(f"imp4.{name}", obj, 2))
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for member_name, member in members(obj):
                if isinstance(member, staticmethod):
                    member = member.__func__
                parts.append(entry(f"{name}.{member_name}", member, 3))
    print("\n".join(parts).rstrip())


if __name__ == "__main__":
    main()
