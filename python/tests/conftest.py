"""Shared helpers of the Python tests: the repository, the CLI program
($ANGUILLA, as make test sets it), and runs of it into scratch folders."""
import os
import subprocess

import numpy as np
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXAMPLES = [os.path.join(ROOT, "examples", n + ".yaml")
            for n in ("propulsion", "turning", "submergence", "spiral")]
CLI = os.path.abspath(os.environ.get("ANGUILLA", os.path.join(ROOT, "build", "anguilla")))
# a discrete run: the spiral's chain of 12 vertebrae for 2 s
DISCRETE = {"body.discretization": "discrete", "numerics.t_end": 2.0,
            "output.snapshots": [0, 1, 2]}


def cli(*args, check=True):
    """Run the CLI program; its CompletedProcess (text)."""
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError("anguilla %s: exit %d: %s" % (" ".join(args), p.returncode, p.stderr))
    return p


def cli_run(config, outdir, sets=None):
    """`anguilla run config -o outdir --set K=V...` (values as the bindings write them)."""
    import json
    args = ["run", config, "-o", str(outdir), "--quiet"]
    for k, v in (sets or {}).items():
        args += ["--set", "%s=%s" % (k, json.dumps(v))]
    return cli(*args)


def same_bits(a, b):
    """Whether two float arrays hold the same doubles, bit for bit."""
    a, b = np.ascontiguousarray(a, np.float64), np.ascontiguousarray(b, np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


@pytest.fixture(scope="session")
def anguilla():
    """The package under test (PYTHONPATH=build/python)."""
    import anguilla as a
    return a
