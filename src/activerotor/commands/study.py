"""Sub-commands ``sweep`` (parameter sweeps, activerotor.study.sweep) and ``report`` (an HTML
report of a run directory, activerotor.study.report)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from activerotor.commands._common import check_range, check_workers, load_rotor_case
from activerotor.errors import InputError, Terminated


def register(sub: argparse._SubParsersAction) -> None:
    from activerotor.limits import SWEEP_BLOCK_DEFAULT as DEFAULT_BLOCK   # not study.runner (xarray)
    p = sub.add_parser("sweep", help="parameter sweep over case-file fields (local pool or dask)")
    p.add_argument("case", help="YAML case file (the base case)")
    p.add_argument("--param", action="append", required=True, metavar="PATH=VALUES",
                   help="a case-file field by dotted path (list indices allowed) and its values: "
                        "START:STOP:STEP or V1,V2,...; e.g. flight.mu=0.05:0.40:0.05 "
                        "(repeatable: the sweep is the product)")
    p.add_argument("--command", default="trim", dest="sweep_command", metavar="NAME",
                   help="what to solve at each point: trim | modes (default trim)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: the usable cores)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="a dask.distributed scheduler to run the points on instead")
    p.add_argument("--block", type=int, default=DEFAULT_BLOCK, metavar="N",
                   help=f"points per warm-started chain (default {DEFAULT_BLOCK}; 1: no warm "
                        "starts)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (sweep.nc, run.json, figures); rerun to resume")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_sweep)

    p = sub.add_parser("report", help="self-contained HTML report of a run directory")
    p.add_argument("run_dir", metavar="RUN_DIR",
                   help="a directory written by an activerotor command's --out")
    p.add_argument("-o", "--output", default=None, metavar="FILE.html",
                   help="report file (default RUN_DIR/report.html)")
    p.set_defaults(func=_report)


def _client(address: str):
    """A dask.distributed Client of the scheduler at ``address`` (InputError if unreachable)."""
    if not address.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
        raise InputError("--scheduler", address, "a scheduler address tcp://HOST:PORT")
    from distributed import Client
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise InputError("--scheduler", address, f"a reachable dask scheduler ({exc})") from None


def _sweep(args: argparse.Namespace) -> int:
    from activerotor.io_atomic import check_output_dir
    from activerotor.study import get_sweep_command, stats_of, sweep
    get_sweep_command(args.sweep_command)
    check_workers(args.workers)
    check_range("--block", args.block, 1, 10_000, "an integer")
    if args.workers is not None and args.scheduler is not None:
        raise InputError("--workers", args.workers, "no --workers with --scheduler (the dask "
                         "cluster has its own)")
    check_output_dir(args.out, replace_sweep=True)   # resumed by the sweep
    case = load_rotor_case(args.case)
    client = _client(args.scheduler) if args.scheduler else None
    try:
        ds = sweep(case, args.param, command=args.sweep_command, executor=client,
                   workers=args.workers, out=args.out, block=args.block,
                   progress=not args.json and sys.stderr.isatty(), flag="--out",
                   case_source=str(args.case))
    except KeyboardInterrupt as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted (Ctrl-C)"
        print(f"activerotor: {what}; the finished points are kept in {args.out}: "
              "rerun the same command to resume", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130
    finally:
        if client is not None:
            client.close()
    stats = stats_of(ds)
    if args.json:
        print(json.dumps(stats.as_dict()))
        return 0
    print(f"{case.name}: {args.sweep_command} sweep of {stats.points} points "
          f"({', '.join(f'{d} x{ds.sizes[d]}' for d in json.loads(ds.attrs['sweep_dims']))}): "
          f"{stats.computed} computed, {stats.reused} reused, {stats.failed} failed")
    for msg in sorted({str(m) for m in ds["message"].values.ravel() if m})[:5]:
        print(f"  failed: {msg}")
    print(f"wrote {Path(args.out) / 'sweep.nc'} and figures in {args.out}")
    return 0


def _report(args: argparse.Namespace) -> int:
    from activerotor.study.report import write_report
    path = write_report(args.run_dir, args.output)
    print(f"wrote {path}")
    return 0
