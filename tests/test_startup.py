"""A command imports only what it uses: ``trim --json`` loads neither the study layer
nor xarray, pandas, dask or scipy (numpy does the trim's linear algebra), and ``--help`` loads
no solver.  Checked on ``sys.modules`` inside a
fresh interpreter running the CLI's ``main`` -- never by timing."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import EXAMPLES, ROOT

#: packages the command must not import (top-level names, and the study layer of activerotor)
_HEAVY = ("xarray", "pandas", "dask", "distributed", "matplotlib", "scipy", "activerotor.study",
          "activerotor.results", "activerotor.plots", "activerotor.control")


def _loaded_after(argv: list[str]) -> tuple[int, list[str], str]:
    """(exit status, the heavy modules in sys.modules after ``activerotor ARGV``, stdout)."""
    code = ("import io, json, sys, contextlib\n"
            "from activerotor.cli import main\n"
            "buf = io.StringIO()\n"
            "with contextlib.redirect_stdout(buf):\n"
            "    try:\n"
            f"        rc = main({argv!r})\n"
            "    except SystemExit as exc:\n"
            "        rc = exc.code\n"
            f"heavy = {_HEAVY!r}\n"
            "hit = sorted(m for m in sys.modules if any(m == h or m.startswith(h + '.') "
            "for h in heavy))\n"
            "print(json.dumps({'rc': rc, 'loaded': hit, 'out': buf.getvalue()}))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, cwd=ROOT,
                          env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin",
                               "OPENBLAS_NUM_THREADS": "1"})
    assert proc.returncode == 0, proc.stderr
    r = json.loads(proc.stdout.strip().splitlines()[-1])
    return r["rc"], r["loaded"], r["out"]


def test_trim_json_imports_no_study_xarray_pandas_dask_or_scipy():
    rc, loaded, out = _loaded_after(["trim", str(EXAMPLES / "hingeless.yaml"), "--json"])
    assert rc == 0
    assert "controls_deg" in json.loads(out)           # the command did its work
    assert loaded == [], loaded


def test_help_imports_no_solver():
    rc, loaded, out = _loaded_after(["--help"])
    assert rc == 0 and "trim" in out
    assert loaded == [], loaded
