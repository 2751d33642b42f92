"""Shared test helpers."""

from __future__ import annotations

import os
import sys

# One BLAS thread for the whole suite (and the CLI subprocesses it starts, which inherit the
# environment), set before numpy is first imported: OpenBLAS reads it when it loads.  The
# solvers' matrices are small ((48 x 858) @ (858 x 9), (48*78) x 9 tensordots, einsums of 9-mode
# blocks); on this 2-core machine threaded OpenBLAS runs them 1.5-5x slower than one thread
# (benchmarks/bench_trim.py prints both).  An explicit OPENBLAS_NUM_THREADS wins.
if "numpy" not in sys.modules:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import copy
import signal
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def study_module(name: str):
    """The shipped study script examples/studies/<name>.py imported as a module (a generator
    for a module fixture: the scripts' directory is on sys.path while the fixture lives)."""
    import importlib
    studies = str(EXAMPLES / "studies")
    sys.path.insert(0, studies)
    try:
        yield importlib.import_module(name)
    finally:
        sys.path.remove(studies)


def example_dict(name: str) -> dict:
    return yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())


def deep_update(base: dict, changes: dict) -> dict:
    out = copy.deepcopy(base)
    for key, val in changes.items():
        if isinstance(val, dict) and isinstance(out.get(key), dict):
            out[key] = deep_update(out[key], val)
        else:
            out[key] = val
    return out


@pytest.fixture
def write_case(tmp_path):
    """Write a case dict (or raw text) to a YAML file and return its path."""
    def _write(data, name: str = "case.yaml") -> Path:
        p = tmp_path / name
        p.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
        return p
    return _write


def residual_jacobian(ffm, op, which: int, psi: float = 0.3, h: float = 1e-7):
    """d r / d p (which = 0), d p' (1) or d p'' (2) of a forward-flight model's modal residual at
    zero deflection and azimuth ``psi``, by central differences (n_modes x n_modes)."""
    import numpy as np
    n = ffm.n_modes
    psi_ = np.array([psi])
    z = np.zeros((1, n))
    J = np.empty((n, n))
    for j in range(n):
        d = np.zeros((1, n))
        d[0, j] = h
        plus, minus = [z, z, z], [z, z, z]
        plus[which], minus[which] = d, -d
        J[:, j] = (ffm.residual(*plus, psi_, op) - ffm.residual(*minus, psi_, op))[0] / (2 * h)
    return J


def run_cli(capsys, *argv):
    """(exit code, stdout, stderr) of ``activerotor ARGV`` run in process (argparse's exits
    included)."""
    from activerotor.cli import main
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def as_from_a_shell() -> None:
    """``preexec_fn`` of a test's subprocess that the test interrupts: the signal dispositions
    and mask a shell gives a program it runs in the foreground (default SIGINT and SIGTERM,
    nothing blocked), whatever the test process inherited.  A test run started in the
    background by a non-interactive shell has SIGINT ignored (POSIX: asynchronous lists ignore
    SIGINT and SIGQUIT), its children inherit that, and Python installs its Ctrl-C handler only
    where SIGINT is not ignored: the interrupted run would never see the Ctrl-C."""
    signal.pthread_sigmask(signal.SIG_SETMASK, [])
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)
