"""The Python example runs as documented."""

import subprocess
import sys

from conftest import REPO


def test_the_notebook_example_runs(tmp_path):
    done = subprocess.run(
        [sys.executable, "examples/notebook.py", str(tmp_path)], cwd=REPO, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert "longest window" in done.stdout
    assert "with a 400,000 m³ top balloon: 121 of 124 instants held" in done.stdout
