"""Retreating-blade stall of the hingeless rotor (docs/airfoils.md Sec. 6): the thesis's linear
airfoil, the NACA 0012 C81 table (quasi-static stall) and the table with Leishman-Beddoes dynamic
stall coupled in the trim, at mu = 0.3 and C_T/sigma = 0.08, 0.10, 0.11, 0.12 (examples/hingeless.yaml,
Drees inflow, propulsive trim).

Prints per case: the controls, C_P/sigma, the tip elastic twist and the torsion moment at 0.3 R
(half peak-to-peak), the 4/rev hub loads (vertical force, vibration index of Eq. 4.1), the stalled fraction of the disk
and the extremes of alpha, C_l, C_m; writes the disk maps and hysteresis loops of the table
cases to docs/images/ (``--figures``).  Takes a few minutes (the dynamic-stall trims).

Run:  PYTHONPATH=src python benchmarks/study_stall.py [--figures]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import yaml

from activerotor.case import parse_case, resolve_airfoil_tables
from activerotor.errors import ConvergenceError
from activerotor.plots import hysteresis_plot, stall_map_plot
from activerotor.response.stall import stall_maps
from activerotor.trim.elastic import trim

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "src/activerotor/data/airfoils/naca0012.c81"
AIRFOILS = ("linear", "naca0012", "naca0012+LB")


def stall_case(ct_sigma: float, mu: float, airfoil: str):
    """The hingeless example at C_T/sigma, mu with the named airfoil model."""
    d = yaml.safe_load((ROOT / "examples/hingeless.yaml").read_text())
    d["flight"] = dict(d["flight"], CT=ct_sigma * d["rotor"]["solidity"], mu=mu)
    if airfoil != "linear":
        d["airfoil"] = {"table": str(TABLE), "c1": d["airfoil"]["c1"]}
    if airfoil.endswith("+LB"):
        d["analysis"] = dict(d["analysis"], dynamic_stall="leishman-beddoes")
    return resolve_airfoil_tables(parse_case(d), ROOT)


def run(ct_sigma: float, mu: float, airfoil: str) -> dict:
    case = stall_case(ct_sigma, mu, airfoil)
    t0 = time.perf_counter()
    r = trim(case)
    dt = time.perf_counter() - t0
    resp = r.response
    L = resp.loads
    j = int(np.argmin(np.abs(L.stations - 0.3)))
    tq = L.torsion_moment[:, j]
    m = stall_maps(resp).summary()
    sigma = case.rotor.solidity
    return {"case": f"CT/s {ct_sigma:.2f} {airfoil}", "time_s": dt,
            **{k: v for k, v in r.controls.degrees().items() if k in ("theta_75", "theta_1c",
                                                                      "theta_1s")},
            "CP/s x1e3": 1e3 * r.power_coefficient / sigma,
            "tip twist pp/2 deg": float(np.degrees(np.ptp(L.tip[:, 2])) / 2),
            "torsion 0.3R pp/2 x1e4": 1e4 * float(np.ptp(tq) / 2),
            "4/rev Fz x1e4": 1e4 * float(resp.hub.vibratory[2]),
            "4/rev index x1e4": 1e4 * float(resp.hub.vibration_index),
            **m, "_response": resp}


def main(figures: bool) -> None:
    mu = 0.3
    rows = []
    for cts in (0.08, 0.10, 0.11, 0.12):
        for af in AIRFOILS:
            try:
                row = run(cts, mu, af)
            except ConvergenceError as exc:
                print(f"CT/s {cts:.2f} {af}: {exc}", flush=True)
                continue
            rows.append(row)
            print(" | ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{v}"
                             for k, v in row.items() if not k.startswith("_")), flush=True)
            if figures and af != "linear":
                figure(row["_response"], cts, mu, af)


def figure(response, cts: float, mu: float, af: str) -> None:
    """docs/images/stall_ctNNN_muMM_AIRFOIL_{maps,loops}.png of a response."""
    maps = stall_maps(response)
    tag = f"stall_ct{int(round(cts * 100)):03d}_mu{int(round(mu * 100)):02d}_{af.replace('+', '_')}"
    stall_map_plot(maps, ROOT / f"docs/images/{tag}_maps.png",
                   f"hingeless, mu = {mu}, C_T/sigma = {cts}, {af}")
    hysteresis_plot(maps, (0.55, 0.75, 0.95), ROOT / f"docs/images/{tag}_loops.png",
                    f"hingeless, mu = {mu}, C_T/sigma = {cts}, {af}: loops")


if __name__ == "__main__":
    main("--figures" in sys.argv[1:])
