"""Run directories from elsewhere: ``report`` reads only files
inside RUN_DIR (no ``../``, absolute paths or symlinks out of it), a tampered or foreign run
directory is bad input (exit 2, one line) in ``report`` and in a sweep's resume, never a
traceback, and a later run removes the temporary siblings a killed run left."""

from __future__ import annotations

import json
import os
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from activerotor.cli import main

from conftest import EXAMPLES
from conftest import run_cli as _run

HINGELESS = EXAMPLES / "hingeless.yaml"
SECRET = "TOP-SECRET-4711"
SWEEP = ["--param", "flight.mu=0.2,0.3", "--workers", "1"]


def _refused(capsys, argv, *fragments):
    code, out, err = _run(capsys, *argv)
    lines = [ln for ln in err.splitlines() if not ln.startswith("activerotor: warning:")]
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    for frag in fragments:
        assert frag in lines[0], (frag, lines[0])
    return out, lines[0]


@pytest.fixture(scope="module")
def trim_result(tmp_path_factory):
    out = tmp_path_factory.mktemp("trim") / "run"
    assert main(["trim", str(HINGELESS), "--mu", "0.3", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def sweep_result(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "run"
    assert main(["sweep", str(HINGELESS), *SWEEP, "--out", str(out), "--json"]) == 0
    return out


@pytest.fixture
def run_copy(trim_result, tmp_path):
    """A private copy of the trim result, to tamper with; a secret file beside it."""
    d = tmp_path / "run"
    shutil.copytree(trim_result, d)
    (tmp_path / "secret.json").write_text(json.dumps({"password": SECRET}))
    (tmp_path / "secret.png").write_bytes(SECRET.encode())
    (tmp_path / "secret.yaml").write_text(f"password: {SECRET}\n")
    return d


def _manifest(d: Path) -> dict:
    return json.loads((d / "run.json").read_text())


def _set_manifest(d: Path, m) -> None:
    (d / "run.json").write_text(json.dumps(m))


def _report_refused(capsys, d: Path, *fragments) -> str:
    out, line = _refused(capsys, ["report", d], "RUN_DIR", *fragments)
    assert not (d / "report.html").exists()
    assert SECRET not in out and SECRET not in line
    return line


# ---- defect 3: report reads only files inside RUN_DIR --------------------------------------

@pytest.mark.parametrize("entry", ["../secret.json", "{abs}/secret.json", "../secret.png",
                                   "{abs}/secret.png", "sub/../../secret.json"],
                         ids=["dotdot-json", "abs-json", "dotdot-png", "abs-png", "sub-dotdot"])
def test_report_refuses_paths_out_of_the_run_dir(capsys, run_copy, entry):
    m = _manifest(run_copy)
    m["files"].append(entry.format(abs=run_copy.parent))
    _set_manifest(run_copy, m)
    _report_refused(capsys, run_copy, "files")


@pytest.mark.parametrize("name, target", [("fanplot.png", "secret.png"),
                                          ("case.yaml", "secret.yaml"),
                                          ("modes.json", "secret.json")])
def test_report_refuses_symlinks_out_of_the_run_dir(capsys, run_copy, name, target):
    m = _manifest(run_copy)
    if name not in m["files"]:
        m["files"].append(name)
        _set_manifest(run_copy, m)
    (run_copy / name).unlink(missing_ok=True)
    (run_copy / name).symlink_to(run_copy.parent / target)
    line = _report_refused(capsys, run_copy, name, "symlink")
    assert "files" in line


def test_report_refuses_a_symlinked_directory(capsys, run_copy):
    (run_copy.parent / "outside").mkdir()
    (run_copy.parent / "outside" / "leak.png").write_bytes(SECRET.encode())
    (run_copy / "sub").symlink_to(run_copy.parent / "outside")
    m = _manifest(run_copy)
    m["files"].append("sub/leak.png")
    _set_manifest(run_copy, m)
    _report_refused(capsys, run_copy, "sub/leak.png", "symlink")


def test_report_refuses_a_symlinked_manifest(capsys, run_copy):
    (run_copy.parent / "other.json").write_text((run_copy / "run.json").read_text())
    (run_copy / "run.json").unlink()
    (run_copy / "run.json").symlink_to(run_copy.parent / "other.json")
    _report_refused(capsys, run_copy, "run.json", "symlink")


def test_report_of_an_untampered_copy_still_works(capsys, run_copy):
    code, out, err = _run(capsys, "report", run_copy)
    assert code == 0, err
    assert SECRET not in (run_copy / "report.html").read_text()


# ---- defect 4: tampered or foreign run directories -----------------------------------------

def _hdf5_bytes() -> bytes:
    return b"\x89HDF\r\n\x1a\n" + bytes(range(256)) * 8


TAMPERED_MANIFESTS = {
    "files-a-string": lambda m: {**m, "files": "solution.nc"},
    "files-not-strings": lambda m: {**m, "files": [1, {"a": 2}]},
    "manifest-a-list": lambda m: [m],
    "manifest-a-number": lambda m: 7,
    "command-not-a-string": lambda m: {**m, "command": ["trim"]},
    "complete-not-bool": lambda m: {**m, "complete": "yes"},
    "sweep-a-string": lambda m: {**m, "sweep": "x"},
    "files-missing": lambda m: {k: v for k, v in m.items() if k != "files"},
    "files-empty-name": lambda m: {**m, "files": [""]},
}


@pytest.mark.parametrize("kind", list(TAMPERED_MANIFESTS))
def test_report_refuses_a_tampered_manifest(capsys, run_copy, kind):
    _set_manifest(run_copy, TAMPERED_MANIFESTS[kind](_manifest(run_copy)))
    _report_refused(capsys, run_copy, "run.json")


@pytest.mark.parametrize("content", [b"\xff\xfe{}", b"{not json", b""],
                         ids=["not-utf8", "not-json", "empty"])
def test_report_refuses_an_unreadable_manifest(capsys, run_copy, content):
    (run_copy / "run.json").write_bytes(content)
    _report_refused(capsys, run_copy, "run.json")


@pytest.mark.parametrize("name, content", [
    ("modes.json", b'{"a": "\xff\xfe"}'),
    ("case.yaml", b"name: \xff\xfe\n"),
    ("solution.nc", _hdf5_bytes()),
    ("solution.nc", pickle.dumps({"a": 1})),
    ("solution.nc", b"CDF\x01" + b"\x00" * 3),
], ids=["json-not-utf8", "yaml-not-utf8", "nc-hdf5", "nc-pickle", "nc-truncated"])
def test_report_refuses_unreadable_files(capsys, run_copy, name, content):
    m = _manifest(run_copy)
    assert name in m["files"] or name == "case.yaml"
    if name not in m["files"]:
        m["files"].append(name)
        _set_manifest(run_copy, m)
    (run_copy / name).write_bytes(content)
    _report_refused(capsys, run_copy, name)


def _tamper_dataset(d: Path, how: str) -> None:
    ds = xr.load_dataset(d / "sweep.nc", engine="scipy")
    if how == "status-missing":
        ds = ds.drop_vars("status")
    elif how == "message-missing":
        ds = ds.drop_vars("message")
    elif how == "status-wrong-shape":
        ds = ds.drop_vars("status").assign(status=("other", np.ones(5, np.int8)))
    elif how == "status-wrong-values":
        ds["status"].values[...] = 7
    elif how == "sweep-dims-not-json":
        ds.attrs["sweep_dims"] = "{not json"
    elif how == "sweep-dims-unknown":
        ds.attrs["sweep_dims"] = json.dumps(["rotor.nope"])
    elif how == "coordinate-changed":
        ds = ds.assign_coords({"flight.mu": [0.25, 0.3]})
    (d / "sweep.nc").unlink()
    ds.to_netcdf(d / "sweep.nc", engine="scipy")


DATASET_TAMPERING = ["status-missing", "message-missing", "status-wrong-shape",
                     "status-wrong-values", "sweep-dims-not-json", "sweep-dims-unknown"]


@pytest.fixture
def sweep_copy(sweep_result, tmp_path):
    d = tmp_path / "sw"
    shutil.copytree(sweep_result, d)
    return d


@pytest.mark.parametrize("how", DATASET_TAMPERING)
def test_report_refuses_a_wrong_shaped_sweep_dataset(capsys, sweep_copy, how):
    _tamper_dataset(sweep_copy, how)
    _report_refused(capsys, sweep_copy, "sweep.nc")


def _resume_refused(capsys, d: Path, *fragments) -> str:
    before = {p.name: p.read_bytes() for p in d.iterdir() if p.is_file()}
    _, line = _refused(capsys, ["sweep", HINGELESS, *SWEEP, "--out", d], "--out", *fragments)
    assert {p.name: p.read_bytes() for p in d.iterdir() if p.is_file()} == before
    return line


@pytest.mark.parametrize("how", DATASET_TAMPERING + ["coordinate-changed"])
def test_resume_refuses_a_wrong_shaped_sweep_dataset(capsys, sweep_copy, how):
    _tamper_dataset(sweep_copy, how)
    _resume_refused(capsys, sweep_copy, "sweep.nc")


@pytest.mark.parametrize("content", [_hdf5_bytes(), pickle.dumps([1, 2]), b""],
                         ids=["hdf5", "pickle", "empty"])
def test_resume_refuses_a_foreign_dataset(capsys, sweep_copy, content):
    (sweep_copy / "sweep.nc").write_bytes(content)
    _resume_refused(capsys, sweep_copy, "sweep.nc")


@pytest.mark.parametrize("kind", ["manifest-a-list", "sweep-a-string", "files-not-strings",
                                  "command-not-a-string"])
def test_resume_refuses_a_tampered_manifest(capsys, sweep_copy, kind):
    _set_manifest(sweep_copy, TAMPERED_MANIFESTS[kind](_manifest(sweep_copy)))
    _resume_refused(capsys, sweep_copy, "run.json")


@pytest.mark.parametrize("content", [b"\xff\xfe{}", b"{not json"], ids=["not-utf8", "not-json"])
def test_resume_refuses_an_unreadable_manifest(capsys, sweep_copy, content):
    (sweep_copy / "run.json").write_bytes(content)
    _resume_refused(capsys, sweep_copy, "run.json")


def test_resume_of_an_untampered_copy_still_works(capsys, sweep_copy):
    code, out, err = _run(capsys, "sweep", HINGELESS, *SWEEP, "--out", sweep_copy, "--json")
    assert code == 0, err
    assert json.loads(out)["reused"] == 2


# ---- defect 6: stale siblings of killed runs -----------------------------------------------

def _leave_stale(parent: Path, name: str) -> list[Path]:
    """What a run killed mid-write leaves beside ``name``: a partial directory (half a result
    set, no lock held) and a moved-aside earlier result."""
    partial = parent / f".{name}.partial-k1ll3d_x"
    partial.mkdir()
    (partial / "solution.nc").write_bytes(b"CDF\x01half")
    old = parent / f".{name}.old-k1ll3d_y"
    old.mkdir()
    (old / "run.json").write_text("{}")
    return [partial, old]


def _siblings(parent: Path, name: str) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(f".{name}."))


@pytest.mark.parametrize("argv", [["modes", HINGELESS], ["trim", HINGELESS, "--mu", "0.3"],
                                  ["sweep", HINGELESS, *SWEEP]], ids=["modes", "trim", "sweep"])
def test_a_later_run_removes_stale_siblings(capsys, tmp_path, argv):
    out = tmp_path / "out"
    _leave_stale(tmp_path, "out")
    code, _, err = _run(capsys, *argv, "--out", out)
    assert code == 0, err
    assert (out / "run.json").is_file()
    assert _siblings(tmp_path, "out") == []


def test_a_live_runs_partial_directory_is_kept(capsys, tmp_path):
    """A partial directory whose run is alive (it holds the lock) is not touched."""
    import fcntl
    out = tmp_path / "out"
    live = tmp_path / ".out.partial-l1v3_run"
    live.mkdir()
    fd = os.open(live, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, _, err = _run(capsys, "modes", HINGELESS, "--out", out)
        assert code == 0, err
        assert live.is_dir()
    finally:
        os.close(fd)
    code, _, err = _run(capsys, "modes", HINGELESS, "--out", out)     # its run is gone now
    assert code == 0, err
    assert not live.exists()


def test_out_through_a_symlink_leaves_no_old_link(capsys, tmp_path):
    """``--out LINK`` (a symlink to an earlier result): the link is replaced by the new result,
    the result it pointed to is left alone, and no ``.LINK.old-XXXX`` stays."""
    real = tmp_path / "earlier"
    assert _run(capsys, "modes", HINGELESS, "--out", real)[0] == 0
    before = {p.name: p.read_bytes() for p in real.iterdir()}
    link = tmp_path / "latest"
    link.symlink_to(real)
    code, _, err = _run(capsys, "modes", HINGELESS, "--out", link)
    assert code == 0, err
    assert link.is_dir() and not link.is_symlink() and (link / "run.json").is_file()
    assert {p.name: p.read_bytes() for p in real.iterdir()} == before
    assert _siblings(tmp_path, "latest") == []


def test_an_old_sibling_is_kept_when_it_is_the_only_result(capsys, tmp_path):
    """Killed between its two renames, a run leaves no DIR and the earlier result as
    ``.DIR.old-XXXX``: that one is not deleted (it is the only copy)."""
    old = tmp_path / ".out.old-k1ll3d_z"
    assert _run(capsys, "modes", HINGELESS, "--out", old)[0] == 0
    code, _, err = _run(capsys, "validate", HINGELESS)
    assert code == 0, err
    from activerotor.io_atomic import check_output_dir
    check_output_dir(tmp_path / "out")
    assert (old / "run.json").is_file()


# ---- defect 9: one sweep at a time into a directory ------------------------------------------

def _locked_by_someone(d: Path) -> bool:
    import fcntl
    fd = os.open(d, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def test_a_concurrent_resume_is_refused(capsys, sweep_copy):
    """A sweep holds its directory locked; a second one into it (a concurrent resume) is one
    clear line, exit 2, and changes nothing (it went ahead before)."""
    import fcntl
    fd = os.open(sweep_copy, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)       # a running sweep's lock
        _resume_refused(capsys, sweep_copy, "another activerotor sweep is running")
    finally:
        os.close(fd)
    code, out, err = _run(capsys, "sweep", HINGELESS, *SWEEP, "--out", sweep_copy, "--json")
    assert code == 0, err


@pytest.mark.parametrize("fresh", [True, False], ids=["new-dir", "resume"])
def test_a_running_sweep_holds_its_directory(tmp_path, fresh):
    from activerotor.study import sweep
    out = tmp_path / "s"
    params = {"flight.mu": [0.2, 0.3, 0.35]}
    if not fresh:               # an interrupted sweep, resumed below

        def stop(n):
            raise KeyboardInterrupt

        with pytest.raises(KeyboardInterrupt):
            sweep(HINGELESS, params, workers=1, block=1, out=out, on_chain=stop)
        assert not _locked_by_someone(out)
    seen = []
    sweep(HINGELESS, params, workers=1, block=1, out=out,
          on_chain=lambda n: seen.append(_locked_by_someone(out)))
    assert len(seen) == (3 if fresh else 2) and all(seen)
    assert not _locked_by_someone(out)          # released at the end


@pytest.mark.parametrize("argv", [["trim", HINGELESS, "--mu", "0.3"], ["modes", HINGELESS]],
                         ids=["trim", "modes"])
def test_another_command_does_not_replace_a_sweep(capsys, sweep_copy, argv):
    """``trim --out`` a sweep directory silently replaced the sweep's points; now refused."""
    before = {p.name: p.read_bytes() for p in sweep_copy.iterdir()}
    _, line = _refused(capsys, [*argv, "--out", sweep_copy], "--out", "sweep")
    assert {p.name: p.read_bytes() for p in sweep_copy.iterdir()} == before
