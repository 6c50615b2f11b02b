"""Shared fixtures: the repository's example scenes, and the imp4 and
imp4c commands the tests compare the module with (IMP4 and IMP4C, which
python/ci.sh sets; by default the debug builds in target/debug)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def command(name):
    path = pathlib.Path(os.environ.get(name.upper()) or ROOT / "target" / "debug" / name)
    if not path.is_file():
        raise RuntimeError(f"{path} is missing: build it (cargo build) or set {name.upper()}")
    return str(path)


@pytest.fixture(scope="session")
def imp4c():
    """Runs imp4c with the arguments given; fails on a non-zero exit."""
    binary = command("imp4c")

    def run(*args):
        done = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done

    return run


@pytest.fixture(scope="session")
def imp4_cli():
    """Runs imp4 with the arguments given; returns the finished process."""
    binary = command("imp4")
    return lambda *args: subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
