"""Seeded mutation fuzz of the shipped cases through the CLI entry point.

Each mutation of a shipped rotor or RAS case goes through ``activerotor validate`` in-process.
A refused mutation must exit 2 with exactly one stderr line of the form ``FIELD: got VALUE;
allowed: ...`` and no traceback; an accepted one must exit 0, and for a sample of the accepted rotor
mutations ``modes --json`` must give finite frequencies (or a one-line exit 2).  The ATR case's
accepted mutations must give finite section properties (validate used to pass
sections that the section analysis refused); a hingeless case with flap inputs and the free
wake's and Peters-He's settings is mutated too.
"""

from __future__ import annotations

import copy
import json
import math
import random
import re

import pytest
import yaml

from activerotor.cli import main

from conftest import EXAMPLES

N_MUTATIONS = 360
SEED = 20240808
ROTOR = ["hingeless", "articulated"]
RAS = ["ras/md900_ras", "ras/mach_scaled_ras", "ras/vandyke_bench_ch6", "ras/md900_bench_ch7"]
_ERROR_LINE = re.compile(r"^activerotor: error: (\S+): got .+; allowed: .+$")
_WARNING = "activerotor: warning:"


def _leaves(data, path=()):
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _leaves(v, path + (i,))
    else:
        yield path, data


def _set(data, path, value):
    cur = data
    for k in path[:-1]:
        cur = cur[k]
    cur[path[-1]] = value


def _delete(data, path):
    cur = data
    for k in path[:-1]:
        cur = cur[k]
    if isinstance(cur, dict):
        del cur[path[-1]]
    else:
        cur.pop(path[-1])


_BAD_VALUES = [float("nan"), float("inf"), -float("inf"), True, False, "10", "abc", None, [],
               {}, 0, -1, 1e30, -1e30, 1e-30, 1e308, 7]


def _mutate(rng: random.Random, data: dict) -> tuple[str, bytes]:
    """One mutation: (description, file bytes)."""
    data = copy.deepcopy(data)
    leaves = [(p, v) for p, v in _leaves(data) if p and p[0] not in ("assumptions", "thesis")]
    op = rng.choice(["value", "value", "value", "scale", "delete", "extra", "rename",
                     "duplicate", "bytes", "truncate"])
    path, old = rng.choice(leaves)
    where = ".".join(map(str, path))
    if op == "value":
        new = rng.choice(_BAD_VALUES)
        _set(data, path, new)
        desc = f"{where} = {new!r}"
    elif op == "scale":
        factor = rng.choice([-1.0, 0.0, 1e-6, 1e6, 10.0, 0.5, 2.0, 1.01])
        new = old * factor if isinstance(old, (int, float)) and not isinstance(old, bool) \
            else factor
        _set(data, path, new)
        desc = f"{where} x {factor}"
    elif op == "delete":
        _delete(data, path)
        desc = f"del {where}"
    elif op == "extra":
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        if isinstance(parent, dict):
            parent[str(path[-1]) + "_x"] = 1.0
        desc = f"extra key next to {where}"
    elif op == "rename":
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        if isinstance(parent, dict):
            parent[str(path[-1])[:-1] or "x"] = parent.pop(path[-1])
        desc = f"renamed {where}"
    text = yaml.safe_dump(data, sort_keys=False)
    if op == "duplicate":
        lines = text.splitlines()
        idx = [i for i, ln in enumerate(lines) if re.match(r"^\s*[A-Za-z_][\w]*: \S", ln)]
        i = rng.choice(idx)
        lines.insert(i + 1, lines[i])
        return f"duplicate line {lines[i].strip()!r}", ("\n".join(lines) + "\n").encode()
    if op == "bytes":
        raw = text.encode()
        i = rng.randrange(len(raw))
        return f"byte 0xff at {i}", raw[:i] + b"\xff" + raw[i:]
    if op == "truncate":
        raw = text.encode()
        i = rng.randrange(1, len(raw))
        return f"truncated at {i}", raw[:i]
    return desc, text.encode()


def _run(capsys, argv):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.slow
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_seeded_mutation_fuzz(tmp_path, capsys):
    rng = random.Random(SEED)
    bases = {n: yaml.safe_load((EXAMPLES / f"{n}.yaml").read_text()) for n in ROTOR + RAS}
    bases.update(_newer_bases())
    counts = {"mutations": 0, "refused": 0, "accepted": 0, "modes_run": 0}
    fields: set[str] = set()
    for k in range(N_MUTATIONS):
        name = rng.choice(list(bases))
        desc, raw = _mutate(rng, bases[name])
        path = tmp_path / f"m{k}.yaml"
        path.write_bytes(raw)
        code, out, err = _run(capsys, ["validate", str(path)])
        counts["mutations"] += 1
        assert "Traceback" not in err, (name, desc, err)
        lines = [ln for ln in err.splitlines() if not ln.startswith(_WARNING)]
        if code == 2:
            counts["refused"] += 1
            assert len(lines) == 1 and out == "", (name, desc, err)
            m = _ERROR_LINE.match(lines[0])
            assert m, (name, desc, lines[0])
            # a NaN the user did not write would be an internal quantity
            assert "got nan" not in lines[0] or "nan" in desc, (name, desc, lines[0])
            fields.add(m.group(1))
            continue
        assert code == 0 and lines == [] and "valid" in out, (name, desc, code, err)
        counts["accepted"] += 1
        if name == "atr":  # valid means the section analysis gives finite properties
            _assert_finite_section(path, desc)
        if name in ROTOR and counts["modes_run"] < 12:
            counts["modes_run"] += 1
            code, out, err = _run(capsys, ["modes", str(path), "--json", "--elements", "4"])
            lines = [ln for ln in err.splitlines() if not ln.startswith(_WARNING)]
            if code == 2:
                assert len(lines) == 1 and _ERROR_LINE.match(lines[0]), (desc, err)
            else:
                assert code == 0, (desc, err)
                freqs = [m["frequency_per_rev"] for m in json.loads(out)["modes"]]
                assert freqs and all(math.isfinite(f) and f >= 0 for f in freqs), desc
    print(f"fuzz: {counts}")
    assert counts["mutations"] >= 300
    assert counts["refused"] >= 200 and counts["accepted"] >= 20
    assert len(fields) >= 40  # the errors name many different fields


def _newer_bases() -> dict[str, dict]:
    """The ATR case (thin-walled active section, active twist; read as YAML 1.2, its 21.7e9 are
    numbers) and the hingeless case with flap inputs, the free wake's and Peters-He's settings:
    the fields of the newer commands' cases."""
    from activerotor.yaml_input import read_yaml
    hl = read_yaml(EXAMPLES / "hingeless.yaml")
    hl["flight"].update(inflow="free-wake", controls_deg={
        "theta_75": 8.0, "flaps": [{"index": 0, "mean": 1.0, "harmonics": {4: {"cos": 1.0}}}]})
    hl["analysis"].update(flaps_in_response=True, free_wake={"dpsi_deg": 10.0, "turns": 2.0,
                                                             "inflow_harmonics": 12},
                          peters_he={"harmonics": 2, "radial": 2})
    return {"atr": read_yaml(EXAMPLES / "atr.yaml"), "hingeless-newer": hl}


def _assert_finite_section(path, desc: str) -> None:
    import numpy as np

    from activerotor.case import load_case
    from activerotor.structure.active_section import analyze, section_from_spec
    spec = load_case(path).blade.section
    if spec is None:
        return
    props = analyze(section_from_spec(spec))
    for name, value in vars(props).items():
        arr = np.asarray(value, dtype=float)
        assert np.all(np.isfinite(arr)), (desc, name)


# ---- run directories: tampered manifests and foreign files (report, sweep resume) ----------
N_RUN_DIR_MUTATIONS = 80
_SECRET = "FUZZ-SECRET-0451"
_JSON_VALUES = [None, True, 0, -1, 1e308, "", "x", "../x", [], {}, [1], ["../secret.png"],
                {"a": 1}, "\u202e", "a" * 300]


def _mutate_run_dir(rng: random.Random, d, outside) -> str:
    """One tampering of the run directory ``d`` (in place); returns what was done."""
    m = json.loads((d / "run.json").read_text())
    files = [f for f in m["files"] if (d / f).is_file()]
    op = rng.choice(["key", "key", "files", "entry", "symlink", "bytes", "truncate", "swap",
                     "manifest-bytes", "manifest-type", "dir-symlink"])
    if op == "key":
        key = rng.choice(list(m) + ["sweep", "extra"])
        m[key] = rng.choice(_JSON_VALUES)
        (d / "run.json").write_text(json.dumps(m))
        return f"run.json {key} = {m[key]!r}"
    if op == "files":
        m["files"] = rng.choice(_JSON_VALUES)
        (d / "run.json").write_text(json.dumps(m))
        return f"files = {m['files']!r}"
    if op == "entry":
        entry = rng.choice(["../secret.png", str(outside / "secret.json"), "a/../../secret.png",
                            "", ".", "sub/", "run.json", "nothere.nc", "/etc/passwd"])
        m["files"].append(entry)
        (d / "run.json").write_text(json.dumps(m))
        return f"files + {entry!r}"
    if op == "symlink":
        f = rng.choice(files)
        (d / f).unlink()
        (d / f).symlink_to(outside / rng.choice(["secret.png", "secret.json", "nothing"]))
        return f"{f} -> outside"
    if op == "dir-symlink":
        (d / "sub").symlink_to(outside)
        m["files"].append("sub/secret.png")
        (d / "run.json").write_text(json.dumps(m))
        return "sub -> outside"
    if op in ("bytes", "truncate", "swap"):
        f = rng.choice(files)
        raw = (d / f).read_bytes()
        if op == "bytes":
            i = rng.randrange(max(1, len(raw)))
            raw = raw[:i] + bytes([rng.randrange(256)]) * rng.randint(1, 8) + raw[i + 1:]
        elif op == "truncate":
            raw = raw[:rng.randrange(max(1, len(raw)))]
        else:
            raw = (d / rng.choice(files)).read_bytes()
        (d / f).write_bytes(raw)
        return f"{op} {f}"
    if op == "manifest-bytes":
        raw = (d / "run.json").read_bytes()
        i = rng.randrange(len(raw))
        (d / "run.json").write_bytes(raw[:i] + b"\xff" + raw[i + 1:])
        return f"run.json byte {i}"
    value = rng.choice([[m], 7, "x", None, True])
    (d / "run.json").write_text(json.dumps(value))
    return f"run.json = {value!r}"


@pytest.mark.slow
def test_seeded_run_dir_fuzz(tmp_path, capsys):
    """Tampered copies of a trim and a sweep result through ``report`` (and a sample through a
    sweep's resume): exit 0 (no outside file read) or one ``FIELD: got ...`` line with exit 2,
    never a traceback."""
    import shutil
    trim_dir, sweep_dir = tmp_path / "trim", tmp_path / "sweep"
    hingeless = str(EXAMPLES / "hingeless.yaml")
    assert main(["trim", hingeless, "--mu", "0.3", "--out", str(trim_dir)]) == 0
    sweep_args = ["sweep", hingeless, "--param", "flight.mu=0.2,0.3", "--workers", "1"]
    assert main([*sweep_args, "--out", str(sweep_dir), "--json"]) == 0
    capsys.readouterr()
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.png").write_bytes(_SECRET.encode())
    (outside / "secret.json").write_text(json.dumps({"p": _SECRET}))
    rng = random.Random(SEED + 1)
    counts = {"refused": 0, "reported": 0, "resumed": 0}
    for k in range(N_RUN_DIR_MUTATIONS):
        base = rng.choice([trim_dir, sweep_dir])
        d = tmp_path / f"r{k}"
        shutil.copytree(base, d, symlinks=True)
        desc = _mutate_run_dir(rng, d, outside)
        resume = base is sweep_dir and k % 8 == 0
        argv = [*sweep_args, "--out", str(d)] if resume else ["report", str(d)]
        code, out, err = _run(capsys, argv)
        lines = [ln for ln in err.splitlines() if not ln.startswith(_WARNING)]
        assert "Traceback" not in err and _SECRET not in out + err, (desc, err)
        if code == 2:
            counts["refused"] += 1
            assert len(lines) == 1 and _ERROR_LINE.match(lines[0]), (desc, err)
            continue
        assert code == 0 and lines == [], (desc, code, err)
        counts["resumed" if resume else "reported"] += 1
        if not resume:
            assert _SECRET not in (d / "report.html").read_text(), desc
    print(f"run-dir fuzz: {counts}")
    assert counts["refused"] >= N_RUN_DIR_MUTATIONS // 3 and counts["reported"] >= 5


# ---- flags of the newer commands --------------------------------------------------------------
N_FLAG_MUTATIONS = 240
_ARGPARSE_LINE = re.compile(r"^activerotor( \S+)+: error: .+$")
_FLAG_VALUES = ["", " ", "nan", "inf", "-inf", "-1", "0", "1e400", "abc", "1,1", "0:", ":",
                "-6000", "99999", "1e-3", "3.5", "\x1b[31m", "4c=1", "0:4c=1,4c=1", "2,", ",",
                "1..3", "0x10", "true", "../x.yaml", "7e-3", "6,6.0", "flight.mu=7e-3"]


class _Accepted(Exception):
    """Raised by the patched solvers: the command accepted its input."""


def _flag_bases() -> dict[str, list[str]]:
    hingeless, atr = str(EXAMPLES / "hingeless.yaml"), str(EXAMPLES / "atr.yaml")
    ras = str(EXAMPLES / "ras" / "md900_ras.yaml")
    return {
        "trim": ["trim", hingeless, "--mu", "0.3", "--inflow", "drees", "--trim", "propulsive",
                 "--elements", "6", "--time-elements", "6", "--flap", "0:4c=1"],
        "control": ["control", hingeless, "--mu", "0.3", "--objective", "vibration",
                    "--harmonics", "4", "--flaps", "0", "--max-deg", "2", "--controller",
                    "global", "--norm", "max", "--workers", "1"],
        "control-ras": ["control", hingeless, "--harmonics", "4", "--actuator", ras,
                        "--actuator-mode", "ras"],
        "design": ["design", hingeless, "--mu", "0.3", "--harmonics", "1", "--max-deg", "4",
                   "--segments", "3", "--maxiter", "2", "--workers", "1"],
        "ibc": ["ibc", atr, "--inflow", "drees", "--harmonic", "3", "--voltage", "500",
                "--phases", "6", "--mu",
                "0.14", "--station", "0.3", "--method", "periodic", "--workers", "1"],
        "ibc-march": ["ibc", atr, "--harmonic", "3", "--voltage", "500", "--method", "march",
                      "--settle", "1", "--on", "0.5", "--off", "0.5", "--skip", "0.1",
                      "--baseline-window", "0.5", "--steps-per-rev", "72"],
        "sweep": ["sweep", hingeless, "--param", "flight.mu=0.1,0.2", "--command", "trim",
                  "--workers", "1", "--block", "2"],
    }


def _mutate_flags(rng: random.Random, argv: list[str]) -> tuple[str, list[str]]:
    argv = list(argv)
    flags = [i for i, a in enumerate(argv) if a.startswith("--") and i + 1 < len(argv)
             and not argv[i + 1].startswith("--")]
    i = rng.choice(flags)
    op = rng.choice(["value", "value", "value", "drop", "twice"])
    if op == "value":
        argv[i + 1] = rng.choice(_FLAG_VALUES)
        return f"{argv[i]} {argv[i + 1]!r}", argv
    if op == "drop":
        return f"without {argv[i]}", argv[:i] + argv[i + 2:]
    return f"{argv[i]} twice", argv + [argv[i], rng.choice(_FLAG_VALUES)]


def test_seeded_flag_fuzz_of_the_newer_commands(tmp_path, capsys, monkeypatch):
    """Mutated flags of trim, control, design, ibc and sweep: each is refused with one line
    (exit 2) or accepted (it reaches the solver, patched here to stop at once), never a
    traceback or a control character on the terminal; an accepted empty value (silently
    ignored) is a failure."""
    import activerotor.control as control
    import activerotor.control.hybrid as hybrid
    import activerotor.control.ibc as ibc
    import activerotor.study.runner as runner
    import activerotor.trim.elastic as elastic

    def accepted(*a, **kw):
        raise _Accepted()

    monkeypatch.chdir(tmp_path)     # a mutated --out (e.g. '0') is a path relative to here

    for mod, name in ((elastic, "trim"), (control, "multicyclic_control"),
                      (hybrid, "hybrid_design"), (ibc, "ibc_sweep"), (runner, "_run")):
        monkeypatch.setattr(mod, name, accepted)
    rng = random.Random(SEED + 2)
    bases = _flag_bases()
    counts = {"refused": 0, "accepted": 0}
    for k in range(N_FLAG_MUTATIONS):
        name = rng.choice(list(bases))
        out_dir = tmp_path / f"o{k}"
        base = bases[name] + (["--out", str(out_dir)] if name != "design" else [])
        desc, argv = _mutate_flags(rng, base)
        try:
            code, out, err = _run(capsys, argv)
        except _Accepted:
            counts["accepted"] += 1
            capsys.readouterr()
            # an empty value is never meaningful: accepted, it was silently ignored
            assert not any(a.startswith("--") and b.strip() == ""
                           for a, b in zip(argv, argv[1:])), (name, desc)
            continue
        lines = [ln for ln in err.splitlines() if not ln.startswith(_WARNING)]
        assert code == 2, (name, desc, code, err)
        assert len(lines) == 1 and out == "" and "Traceback" not in err, (name, desc, err)
        assert _ERROR_LINE.match(lines[0]) or _ARGPARSE_LINE.match(lines[0]), (desc, lines[0])
        assert "\x1b" not in err, (desc, err)
        assert not out_dir.exists(), desc
        counts["refused"] += 1
    print(f"flag fuzz: {counts}")
    assert counts["refused"] >= N_FLAG_MUTATIONS // 2 and counts["accepted"] >= 20
