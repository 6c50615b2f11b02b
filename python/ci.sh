#!/usr/bin/env bash
# The Python module's CI (issue 23): builds the wheel with maturin,
# installs it into a fresh virtual environment, and runs python/tests
# (against the imp4 and imp4c commands) and the tour notebook there.
#
# The wheel is built with the dev profile into the workspace's target
# folder, which the commands' debug build shares: only pyo3, numpy and the
# extension itself are compiled for it. `pip install ./python` alone
# builds a release wheel, as a user wants it.
set -euo pipefail
cd "$(dirname "$0")/.."

# The commands as the README's test command builds them (so after it, in
# CI, this builds nothing).
cargo test --no-run --test cli_check
venv="$(mktemp -d)/venv"
python3 -m venv "$venv"
# Without isolation pip runs the venv's maturin, which must be on PATH.
export PATH="$venv/bin:$PATH"
"$venv/bin/pip" install --quiet \
    maturin==1.16.0 numpy==2.4.6 pytest==9.2.0 nbclient==0.11.0 nbformat==5.11.1 \
    ipykernel==7.4.0 matplotlib==3.11.2 pillow==13.0.0 anywidget==0.11.0 ipywidgets==8.1.9
MATURIN_PEP517_ARGS="--profile dev" "$venv/bin/pip" install --quiet --no-build-isolation ./python

export IMP4="$PWD/target/debug/imp4" IMP4C="$PWD/target/debug/imp4c"
# The tests import the installed wheel, not the sources beside them.
(cd python/tests && "$venv/bin/python" -m pytest -q -p no:cacheprovider .)
"$venv/bin/python" python/tests/run_notebook.py python/examples/tour.ipynb
