"""docs/python.md is what python/gen_docs.py makes of the docstrings."""

import subprocess
import sys

from conftest import ROOT


def test_docs_python_md_is_generated_from_the_docstrings():
    made = subprocess.run([sys.executable, str(ROOT / "python" / "gen_docs.py")],
                          capture_output=True, text=True, check=True).stdout
    committed = (ROOT / "docs" / "python.md").read_text()
    assert committed == made, "run: python python/gen_docs.py > docs/python.md"
