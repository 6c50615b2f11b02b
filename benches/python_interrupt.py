"""How soon Ctrl-C stops a CPU render from Python (docs/python.md).

    python benches/python_interrupt.py

with the imp4 module installed (python/ci.sh's venv, or pip install
./python). Renders the tiger at 300x300 once to the end, then again with
SIGINT sent 0.5 s in, and prints both times: the second is the interrupt's
latency plus its 0.5 s.
"""

import os
import pathlib
import signal
import threading
import time

import imp4

TIGER = pathlib.Path(__file__).resolve().parents[1] / "examples" / "tiger.imp4"
KEYWORDS = dict(backend="cpu", samples=100, tree_depth=0)

scene = imp4.load(TIGER)
start = time.time()
scene.render(300, 300, **KEYWORDS)
print(f"whole render: {time.time() - start:.2f} s")
start = time.time()
threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
try:
    scene.render(300, 300, **KEYWORDS)
    print(f"not interrupted: {time.time() - start:.2f} s")
except KeyboardInterrupt:
    print(f"interrupted at 0.5 s, returned at {time.time() - start:.2f} s")
