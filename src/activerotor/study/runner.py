"""Parameter sweeps: the product of swept case-file fields, solved point by point on a local
process pool (activerotor.parallel.local_executor) or any executor with the
``concurrent.futures`` interface (e.g. a ``dask.distributed.Client``), merged into one xarray
Dataset with the swept fields as dimensions.

Work is sent in *chains*: runs of up to ``block`` neighbouring points along one swept dimension
(the advance ratio when it is swept, else the last), solved in order in one task, each point
warm-started from the previous one (for the
trim: ``trim(start=previous)``, the continuation of Sec. 2.5.2's Newton iteration).  The chains
depend only on the grid and ``block``, never on the executor or the number of workers, so a sweep
gives the same numbers on a process pool, a dask cluster or one process.

With an output directory the Dataset is rewritten atomically (temporary file, rename) as chains
finish (at most once a second, and at the end or on an interruption), with each point's status
(pending / done / failed and the error message); a rerun of the
same sweep into the same directory reuses the done points and solves the others (failed points
are tried again).  A worker process that dies takes its chain with it: the pool is restarted and
the chain run again (up to ``retries`` times; dask reschedules a dead worker's task itself).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import queue
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import BrokenExecutor, Executor, Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
import yaml

from activerotor._version import __version__
from activerotor.case import Case, load_case
from activerotor.errors import InputError, short_repr
from activerotor.limits import SWEEP_BLOCK_DEFAULT
from activerotor.io_atomic import (MANIFEST, try_lock, check_output_dir, partial_dir,
                                   read_manifest, read_member, remove_stale_siblings)
from activerotor.parallel import SerialExecutor, is_dask, local_executor, shutdown_now
from activerotor.study.commands import Point, SweepCommand, get_sweep_command, one_line, run_chain
from activerotor.study.checks import load_netcdf, sweep_dims_of
from activerotor.study.params import Param, as_params, case_at

__all__ = ["sweep", "SweepStats", "STATUS", "DATASET", "DEFAULT_BLOCK"]

#: status codes of the ``status`` variable (CF flag_values / flag_meanings)
STATUS = {"pending": 0, "done": 1, "failed": 2}
#: the sweep's netCDF file in its output directory
DATASET = "sweep.nc"
#: the Dataset is rewritten after a chain at most this often (s), and always at the end or on
#: an interruption: ~20 ms per write would otherwise be 10-20 % of a 0.1-0.2 s trim
SAVE_INTERVAL_S = 1.0
#: points per warm-started chain (limits.SWEEP_BLOCK_DEFAULT: the CLI reads it without this module)
DEFAULT_BLOCK = SWEEP_BLOCK_DEFAULT


@dataclass(frozen=True)
class SweepStats:
    """What ``activerotor sweep --json`` prints."""

    points: int
    computed: int
    reused: int
    failed: int
    out: str | None

    def as_dict(self) -> dict:
        return {"points": self.points, "computed": self.computed, "reused": self.reused,
                "failed": self.failed, "out": self.out}


def chains(shape: tuple[int, ...], todo: Sequence[int], block: int,
           axis: int = -1) -> list[list[int]]:
    """Runs of at most ``block`` consecutive points of ``todo`` (flat C-order indices) along
    dimension ``axis``; a point's chain depends only on its position and ``block``."""
    axis = axis % len(shape)
    groups: dict[tuple, list[int]] = {}
    for i in sorted(todo):          # increasing along ``axis`` within each line
        pos = np.unravel_index(i, shape)
        line = tuple(int(p) for k, p in enumerate(pos) if k != axis)
        groups.setdefault((line, int(pos[axis]) // block), []).append(i)
    return list(groups.values())


class _Results:
    """The sweep's arrays: status and message per point and the command's outputs, allocated
    from the first point that returns them (NaN / empty where not done)."""

    def __init__(self, params: Sequence[Param]):
        self.params = tuple(params)
        self.dims = tuple(p.path for p in params)
        self.shape = tuple(len(p.values) for p in params)
        n = int(np.prod(self.shape))
        self.status = np.zeros(n, np.int8)
        self.message = np.array([""] * n, dtype=object)
        self.vars: dict[str, tuple[tuple[str, ...], np.ndarray, dict]] = {}
        self.coords: dict[str, np.ndarray] = {}

    @property
    def n(self) -> int:
        return self.status.size

    def set(self, index: int, status: str, message: str,
            point: Point | xr.Dataset | None) -> None:
        if point is not None:
            try:
                self._store(index, point if isinstance(point, Point) else Point.of(point))
            except InputError as exc:
                status, message, point = "failed", one_line(exc), None
        self.status[index] = STATUS[status]
        self.message[index] = message

    def _store(self, index: int, point: Point) -> None:
        for name, c in point.coords.items():
            c = np.asarray(c)
            if name in self.coords and not np.array_equal(self.coords[name], c):
                raise InputError(f"coordinate {name}", list(c),
                                 f"the same as at the other points {list(self.coords[name])}")
            self.coords.setdefault(name, c)
        for name, (dims, values, attrs) in point.data.items():
            v = np.asarray(values)
            if name not in self.vars:
                text = v.dtype.kind in "OUS"
                arr = np.full((self.n,) + v.shape, "" if text else np.nan,
                              dtype=object if text else float)
                self.vars[name] = (tuple(dims), arr, dict(attrs))
            known, arr, _ = self.vars[name]
            if tuple(dims) != known or arr.shape[1:] != v.shape:
                raise InputError(f"output {name}", f"dims {tuple(dims)} shape {v.shape}",
                                 f"dims {known} shape {arr.shape[1:]} as at the other points")
            arr[index] = v

    def dataset(self, attrs: dict) -> xr.Dataset:
        coords: dict[str, Any] = {d: (d, np.asarray(p.values)) for d, p in
                                  zip(self.dims, self.params)}
        data = {
            "status": (self.dims, self.status.reshape(self.shape),
                       {"long_name": "point status", "flag_values": np.array([0, 1, 2], np.int8),
                        "flag_meanings": "pending done failed"}),
            "message": (self.dims, self.message.reshape(self.shape),
                        {"long_name": "error message of a failed point"}),
        }
        for name, (dims, arr, a) in self.vars.items():
            data[name] = (self.dims + tuple(dims), arr.reshape(self.shape + arr.shape[1:]), a)
        coords.update({k: (k, v) for k, v in self.coords.items()})
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def load(self, ds: xr.Dataset) -> None:
        """Take the arrays of an earlier run of the same sweep (resume)."""
        self.status = ds["status"].values.astype(np.int8).reshape(-1).copy()
        self.message = np.array([str(m) for m in ds["message"].values.reshape(-1)], dtype=object)
        self.coords = {str(k): v.values.copy() for k, v in ds.coords.items() if k not in self.dims}
        nd = len(self.dims)
        for key, v in ds.data_vars.items():
            name = str(key)
            if name in ("status", "message"):
                continue
            arr = v.values.reshape((self.n,) + v.shape[nd:])
            arr = arr.astype(object) if arr.dtype.kind in "OUS" else arr.astype(float)
            self.vars[name] = (tuple(str(d) for d in v.dims[nd:]), arr.copy(), dict(v.attrs))


def _same(a: Any, b: Any) -> bool:
    """A stored coordinate value equals a swept one (numbers by value, others as text)."""
    if isinstance(b, bool):
        return isinstance(a, (bool, int)) and a in (0, 1) and bool(a) == b
    if isinstance(b, (int, float)):
        return isinstance(a, (int, float)) and not isinstance(a, bool) and float(a) == float(b)
    return str(a) == str(b)


def _spec(case: Case, params: Sequence[Param], command: SweepCommand) -> dict:
    return {"command": command.name,
            "params": [[p.path, list(p.values)] for p in params],
            "case": case.model_dump(mode="json")}


def _digest(spec: dict) -> str:
    return hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.part")
    try:
        tmp.write_text(json.dumps(data, indent=2, default=str) + "\n")
        os.replace(tmp, path)
    except BaseException:       # a full disk: no half-written .part left behind
        tmp.unlink(missing_ok=True)
        raise


def _write_dataset(ds: xr.Dataset, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.part")
    try:
        ds.to_netcdf(tmp, engine="scipy")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


class _OutDir:
    """A sweep's output directory: run.json (the manifest, ``complete`` once no point is
    pending), case.yaml (the base case), sweep.nc; figures when complete."""

    def __init__(self, path: str | Path, flag: str, spec: dict, case: Case,
                 case_source: str | None):
        self.flag = flag
        self.shown = str(path)
        self.path = check_output_dir(path, flag, replace_sweep=True)
        self.spec = spec
        self.digest = _digest(spec)
        self.case = case
        self.case_source = case_source
        self._lock: int | None = None

    def lock(self) -> None:
        """Hold an exclusive flock on an existing directory for the whole sweep: a second
        sweep (a concurrent resume) into it is refused with one line."""
        if not self.path.is_dir() or self.path.is_symlink():
            return              # a new directory: create() takes its lock
        try:
            fd = os.open(self.path, os.O_RDONLY)
        except OSError as exc:
            raise InputError(self.flag, self.shown, f"a readable directory ({exc.strerror or exc})"
                             ) from None
        if not try_lock(fd):
            os.close(fd)
            raise InputError(self.flag, self.shown, "a directory no other sweep is writing: "
                             "another activerotor sweep is running into it (wait for it to end, "
                             "or stop it, then rerun to resume)")
        self._lock = fd

    def release(self) -> None:
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def existing(self) -> xr.Dataset | None:
        """The dataset of an earlier run of the same sweep, or None for a new directory.  The
        directory is checked as one from elsewhere would be: its manifest against the schema
        (activerotor.io_atomic.read_manifest), its dataset's shape and coordinates against this
        sweep (an InputError, never a traceback, for anything that does not fit)."""
        manifest = self.path / MANIFEST
        if not manifest.is_file() and not manifest.is_symlink():
            return None
        allowed = ("a new or empty directory, or the output of the same sweep (same case, "
                   "command and parameters) to resume")
        try:
            m = read_manifest(self.path, self.flag, self.shown, required=("command",))
            cmd = m["command"]
            if cmd != "sweep":
                what = cmd if cmd.isprintable() and len(cmd) <= 40 else short_repr(cmd, 40)
                raise InputError(self.flag, self.shown, f"{allowed}; it holds a {what} result")
            m = read_manifest(self.path, self.flag, self.shown)     # every key of a sweep's
        except InputError as exc:
            raise InputError(self.flag, self.shown, f"{allowed}; {exc.allowed.split('; ', 1)[-1]}"
                             ) from None
        if not isinstance(m.get("sweep"), dict) or m["sweep"].get("spec_sha256") != self.digest:
            raise InputError(self.flag, self.shown, f"{allowed}; it holds a different sweep")
        try:
            ds = load_netcdf(read_member(self.path, DATASET, self.flag, self.shown))
            sweep_dims_of(ds, [p[0] for p in self.spec["params"]])
            for path, values in self.spec["params"]:
                have = ds[path].values
                if have.shape != (len(values),) or not all(
                        _same(a, b) for a, b in zip(have.tolist(), values)):
                    raise ValueError(f"its {path} values {short_repr(have.tolist(), 60)} are not "
                                     f"this sweep's {short_repr(list(values), 60)}")
        except InputError as exc:
            raise InputError(self.flag, self.shown, f"{allowed}; {exc.allowed.split('; ', 1)[-1]}"
                             ) from None
        except ValueError as exc:
            raise InputError(self.flag, self.shown, f"{allowed}; its {DATASET} is not this "
                             f"sweep's dataset: {exc}") from None
        return ds

    def create(self, ds: xr.Dataset, counts: dict) -> None:
        """The directory with its manifest, case and first dataset, renamed into place."""
        target = self.path
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            tmp, lock = partial_dir(target)
        except OSError as exc:
            raise InputError(self.flag, self.shown, f"a writable location ({exc.strerror or exc})"
                             ) from None
        try:
            (tmp / "case.yaml").write_text(yaml.safe_dump(self.case.model_dump(mode="json"),
                                                          sort_keys=False))
            _write_dataset(ds, tmp / DATASET)
            _write_json(tmp / MANIFEST, self.manifest(counts, ["case.yaml", DATASET]))
            if target.is_dir():
                target.rmdir()      # check_output_dir allowed only an empty directory here
            tmp.rename(target)
            remove_stale_siblings(target)
        except OSError as exc:
            shutil.rmtree(tmp, ignore_errors=True)
            os.close(lock)
            raise InputError(self.flag, self.shown, f"a writable location ({exc.strerror or exc})"
                             ) from None
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            os.close(lock)
            raise
        self.release()
        self._lock = lock           # the partial's lock, now on DIR, held for the sweep

    def manifest(self, counts: dict, files: list[str], complete: bool = False) -> dict:
        return {"command": "sweep", "case": self.case_source, "activerotor_version": __version__,
                "files": sorted(files), "complete": complete,
                "sweep": {"command": self.spec["command"], "params": self.spec["params"],
                          "spec_sha256": self.digest, **counts}}

    def update(self, ds: xr.Dataset, counts: dict, complete: bool = False,
               figures: Sequence[str] = ()) -> None:
        try:
            _write_dataset(ds, self.path / DATASET)
            files = ["case.yaml", DATASET, *figures]
            _write_json(self.path / MANIFEST, self.manifest(counts, files, complete))
        except OSError as exc:      # disk full, directory removed: one line, exit 2
            raise InputError(self.flag, self.shown, f"a writable location ({exc.strerror or exc})"
                             ) from None


def sweep(case: Case | str | Path, params: Mapping[str, Any] | Sequence[str],
          command: str | SweepCommand = "trim", executor: Executor | None = None, *,
          workers: int | None = None, out: str | Path | None = None,
          block: int = DEFAULT_BLOCK, retries: int = 2, progress: bool = False,
          on_chain: Callable[[int], None] | None = None, flag: str = "out",
          case_source: str | None = None) -> xr.Dataset:
    """Solve ``command`` ('trim', 'modes', or a registered SweepCommand) at every point of the
    product of ``params`` (case-file path -> values; see activerotor.study.params) and return
    one Dataset with the swept fields as dimensions (coordinates in the case file's units),
    a ``status`` (0 pending, 1 done, 2 failed) and ``message`` per point, and the command's
    outputs.  ``attrs`` hold the counts (points, computed, reused, failed).

    ``executor``: anything with ``submit`` returning futures (concurrent.futures or dask);
    default a local pool of ``workers`` processes (one BLAS thread each), in-process for one.
    ``out``: a directory written incrementally (resumable); ``block``: points per warm-started
    chain (1: no warm starts); ``retries``: restarts of the local pool after a worker died;
    ``on_chain(n_finished)``: called after each chain is recorded; ``flag``: the name of
    ``out`` in error messages; ``case_source``: the case file's path for the manifest.
    """
    source = case_source
    if not isinstance(case, Case):
        source = source or str(case)
        case = load_case(case)
    cmd = get_sweep_command(command)
    if not (isinstance(block, int) and block >= 1):
        raise InputError("block", block, "an integer >= 1 (points per warm-started chain)")
    ps = as_params(case, params)
    direct_paths = [p.path for p in ps if p.path in cmd.direct]
    for p in ps:        # values the command takes directly: checked by the case schema too
        if p.path in cmd.direct:
            for v in p.values:
                case_at(case, [p], [v])
    points = list(itertools.product(*[p.values for p in ps]))
    cases: dict[tuple, Case] = {}
    point_case: list[Case] = []
    directs: list[dict] = []
    for values in points:      # every point's case validated before any solve
        key = tuple(v for p, v in zip(ps, values) if p.path not in cmd.direct)
        if key not in cases:
            cases[key] = case_at(case, ps, values, skip=direct_paths)
        point_case.append(cases[key])
        directs.append({cmd.direct[p.path]: v for p, v in zip(ps, values) if p.path in cmd.direct})
    spec = _spec(case, ps, cmd)
    res = _Results(ps)
    attrs = {"title": f"activerotor sweep: {case.name}", "activerotor_version": __version__,
             "case": case.name, "command": cmd.name, "sweep_dims": json.dumps(res.dims),
             "block": block, "spec_sha256": _digest(spec),
             "case_yaml": yaml.safe_dump(case.model_dump(mode="json"), sort_keys=False)}
    outdir = _OutDir(out, flag, spec, case, source) if out is not None else None
    try:
        if outdir is not None:
            outdir.lock()           # one sweep at a time into a directory
            earlier = outdir.existing()
            if earlier is not None:
                try:
                    res.load(earlier)
                except (ValueError, KeyError, TypeError, IndexError) as exc:
                    raise InputError(flag, str(out), f"the output of the same sweep to resume; its "
                                     f"{DATASET} cannot be used ({one_line(exc)})") from None
        reused = int(np.sum(res.status == STATUS["done"]))
        todo = [i for i in range(res.n) if res.status[i] != STATUS["done"]]
        for i in todo:
            res.status[i], res.message[i] = STATUS["pending"], ""
        # chains along a swept field the command takes directly (the trim's mu: the full warm start
        # of the same case), else along the last one
        axis = next((k for k, p in enumerate(ps) if p.path in cmd.direct), len(ps) - 1)
        work = chains(res.shape, todo, block, axis)
        counter = {"computed": 0}

        def counts() -> dict:
            s = res.status
            return {"points": res.n, "done": int(np.sum(s == 1)), "failed": int(np.sum(s == 2)),
                    "pending": int(np.sum(s == 0)), "computed": counter["computed"],
                    "reused": reused}

        def snapshot() -> xr.Dataset:
            return res.dataset({**attrs, **counts()})

        if outdir is not None:
            if earlier is None:
                outdir.create(snapshot(), counts())
            else:
                outdir.update(snapshot(), counts())
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=res.n, initial=reused, unit="pt", desc=f"sweep {cmd.name}",
                       dynamic_ncols=True, leave=True)
        own = executor is None
        ex = local_executor(workers) if own else executor
        try:
            _run(ex, own, workers, cmd, work, point_case, directs, res, retries, counter,
                 lambda: outdir.update(snapshot(), counts()) if outdir else None, bar, on_chain)
            ex = None
        finally:
            if bar is not None:
                bar.close()
            if own and ex is not None:
                shutdown_now(ex)
        ds = snapshot()
        if outdir is not None and not np.any(res.status == STATUS["pending"]):
            from activerotor.study.figures import sweep_figures
            try:
                figs = sweep_figures(ds, outdir.path)
            except OSError as exc:      # the points are saved; a rerun draws the figures
                raise InputError(flag, str(out), f"a writable location ({exc.strerror or exc}); "
                                 "the points are saved, rerun to draw the figures") from None
            outdir.update(ds, counts(), complete=True, figures=[f.name for f in figs])
        ds.attrs["out"] = str(outdir.path) if outdir else ""
        return ds
    finally:
        if outdir is not None:
            outdir.release()


def stats_of(ds: xr.Dataset) -> SweepStats:
    """The counts of a sweep's Dataset (``sweep`` return value)."""
    a = ds.attrs
    return SweepStats(int(a["points"]), int(a["computed"]), int(a["reused"]),
                      int(np.sum(ds["status"].values == STATUS["failed"])), a.get("out") or None)


def _run(ex: Any, own: bool, workers: int | None, cmd: SweepCommand, work: list[list[int]],
         point_case: list[Case], directs: list[dict], res: _Results, retries: int,
         counter: dict, save: Callable[[], None], bar: Any,
         on_chain: Callable[[int], None] | None) -> None:
    """Submit the chains, record each as it finishes (``save`` at most every SAVE_INTERVAL_S and
    at the end), restart an own pool whose worker died and run its chains again."""
    done_q: queue.Queue = queue.Queue()
    attempts = [0] * len(work)
    generation = {"n": 0}
    pending: dict[Any, tuple[int, int]] = {}
    waiting = list(range(len(work)))[::-1]
    # one chain at a time in-process (so that each is recorded before the next starts)
    window = 1 if isinstance(ex, SerialExecutor) else len(work)
    holder = {"ex": ex}
    finished = 0

    def submit(b: int) -> None:
        items = [(i, point_case[i], directs[i]) for i in work[b]]
        kw = {"pure": False} if is_dask(holder["ex"]) else {}
        try:
            fut = holder["ex"].submit(run_chain, cmd, items, attempts[b], **kw)
        except (BrokenExecutor, RuntimeError) as exc:   # a broken or shut-down executor
            fut = Future()
            fut.set_exception(exc)
        pending[fut] = (b, generation["n"])
        fut.add_done_callback(done_q.put)

    last_save = time.monotonic()
    try:
        while waiting or pending:
            while waiting and len(pending) < window:
                submit(waiting.pop())
            try:
                fut = done_q.get(timeout=0.5)
            except queue.Empty:
                continue
            b, gen = pending.pop(fut)
            try:
                records = fut.result()
            except BrokenExecutor as exc:
                if own and attempts[b] < retries:
                    if gen == generation["n"]:      # the first report of this pool's death
                        shutdown_now(holder["ex"])
                        holder["ex"] = local_executor(workers)
                        generation["n"] += 1
                    attempts[b] += 1
                    waiting.append(b)
                    continue
                records = [(i, "failed", one_line(exc), None) for i in work[b]]
            except Exception as exc:  # noqa: BLE001 - e.g. dask's KilledWorker after retries
                records = [(i, "failed", one_line(exc), None) for i in work[b]]
            for index, status, message, point in records:
                res.set(index, status, message, point)
                counter["computed"] += 1
            if time.monotonic() - last_save >= SAVE_INTERVAL_S:
                save()
                last_save = time.monotonic()
            finished += 1
            if bar is not None:
                bar.update(len(records))
            if on_chain is not None:
                on_chain(finished)
    except BaseException:
        for fut in pending:
            fut.cancel()
        if own:
            shutdown_now(holder["ex"])
        raise
    finally:
        save()          # everything recorded so far, also on Ctrl-C
    if own:
        holder["ex"].shutdown(wait=True)
