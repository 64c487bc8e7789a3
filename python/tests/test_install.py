"""The README's install command: build/python into a fresh virtual
environment with pip, no package index reached (--no-index), then the
package imported from there runs the spiral."""
import os
import subprocess
import sys

from conftest import EXAMPLES, ROOT

PKG = os.path.dirname(os.path.dirname(os.path.abspath(__import__("anguilla").__file__)))


def test_pip_install_without_an_index(tmp_path):
    assert os.path.exists(os.path.join(PKG, "pyproject.toml")), PKG  # make python made it
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation",
                          "--no-index", "--no-cache-dir", PKG], capture_output=True, text=True)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    code = ("import anguilla, sys; r = anguilla.run(sys.argv[1]); "
            "print(anguilla.__file__, r.status, len(r.head['t']))")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "ANGUILLA_LIBRARY")}
    p = subprocess.run([str(venv / "bin" / "python"), "-c", code, EXAMPLES[3]],
                       capture_output=True, text=True, cwd=str(tmp_path), env=env)
    assert p.returncode == 0, p.stderr
    where, status, n = p.stdout.split()
    assert where.startswith(str(venv)) and status == "ok" and int(n) == 501
