"""Every Python block of docs/python.md runs, in order, in a scratch folder
(examples/ linked there, out/run.h5 made by the CLI first); the worked
examples produce their figure and an optimum better than the start."""
import math
import os
import re

import pytest

from conftest import ROOT, cli_run


def blocks():
    """The ```python blocks of docs/python.md."""
    with open(os.path.join(ROOT, "docs", "python.md")) as f:
        return re.findall(r"```python\n(.*?)```", f.read(), re.S)


def test_docs_python_blocks_run(anguilla, tmp_path, monkeypatch):
    for m in ("scipy", "matplotlib", "h5py"):  # Debian's python3-* (scripts/install-deps.sh)
        pytest.importorskip(m)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    os.symlink(os.path.join(ROOT, "examples"), tmp_path / "examples")
    cli_run(os.path.join(ROOT, "examples", "spiral.yaml"), tmp_path / "out",
            {"output.format": "hdf5", "numerics.t_end": 1.0, "output.snapshots": [1.0]})
    code = blocks()
    assert len(code) >= 5
    ns = {}
    for i, b in enumerate(code):
        exec(compile(b, "docs/python.md block %d" % (i + 1), "exec"), ns)
    # the sweep: six finite speeds and costs, the figure
    assert len(ns["speeds"]) == 6 and all(math.isfinite(v) for v in ns["speeds"] + ns["cots"])
    assert max(ns["speeds"]) > 0.05 and os.path.getsize(tmp_path / "sweep.png") > 5000
    # the optimisation: better than where it started
    assert ns["res"].fun < ns["cost"](ns["x0"])
    # the threads' runs and the Python gait's
    assert len(ns["runs"]) == 4 and ns["run"].status == "ok"
