#!/usr/bin/python3
"""The Python examples docs/tasks.md and docs/python.md show run as printed (examples/python/):
each writes its figure; layers.py's thickest layer is the sweep's own, checked against a solve."""
import os
import pathlib
import subprocess
import sys

import pytest

import granflow

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python"


@pytest.mark.parametrize("script", ["figure9.py", "layers.py"])
def test_example_runs_and_writes_its_figure(script, tmp_path):
    png = tmp_path / "out.png"
    r = subprocess.run([sys.executable, str(EXAMPLES / script), str(png)], capture_output=True, text=True,
                       env=dict(os.environ), timeout=120)
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 10_000
    if script == "layers.py":
        want = granflow.chute(EXAMPLES.parents[1] / "scenes/paper-fig9.toml", set={"chute.half_width_d": 200}).summary
        assert f"delta_u = {want['delta_u_d']:.2f} d" in r.stdout
