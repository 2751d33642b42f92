"""Shared helpers of the shipped control studies (run from anywhere; they import the installed
or the in-tree package)."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))

from activerotor.case import load_case  # noqa: E402
from activerotor.control import (Channel, ControlSettings, multicyclic_control,  # noqa: E402
                                 multicyclic_study)

DOCS = ROOT / "docs"


def atr_variant(case, label: str, link: bool = True, diag: bool = False, cg25: bool = False,
                link_scale: float = 1.0, gj_scale: float = 1.0, torque_scale: float = 1.0):
    """The ATR case with the choices of the paper's Table 1 (no pitch link: torsion clamped at
    the root; ``diag``: the couplings K13, K15, K25, K35 zeroed; ``cg25``: the c.g. on the
    25 % chord reference line) and scalings of the link stiffness, GJ (K55) and the actuator
    torque."""
    from activerotor.case import parse_case
    d = case.model_dump(exclude_none=True)
    if not link:
        d["rotor"].pop("pitch_link")
    elif link_scale != 1.0:
        d["rotor"]["pitch_link"]["stiffness"] *= link_scale
    table = d["blade"]["table"]
    if diag:
        for k in ("K13", "K15", "K25", "K35"):
            table[k] = [0.0] * len(table[k])
    if cg25:
        table["eg"] = [0.0] * len(table["eg"])
    table["K55"] = [v * gj_scale for v in table["K55"]]
    if torque_scale != 1.0:
        from activerotor.response.twist import TwistSectionModel
        d["blade"]["active_twist"]["torque_per_volt_Nm"] = (
            torque_scale * TwistSectionModel(case).torque_per_volt_Nm)
    return parse_case(d, source=label)


def case_with(name: str, flaps: list[tuple[float, float]] | None = None, **analysis):
    """An example case with its flap spans replaced (same flap properties) and analysis
    settings changed."""
    case = load_case(ROOT / "examples" / f"{name}.yaml")
    upd = {}
    if flaps is not None:
        proto = case.flaps[0]
        upd["flaps"] = [proto.model_copy(update={"start": s, "end": e}) for s, e in flaps]
    if analysis:
        upd["analysis"] = case.analysis.model_copy(update=analysis)
    return case.model_copy(update=upd) if upd else case


def with_flight(case, inflow: str | None = None, mu: float | None = None,
                alpha_s: float | None = None):
    """The case with its flight section's inflow, advance ratio or shaft angle (deg, positive
    nose down) replaced where given."""
    upd = {k: v for k, v in (("inflow", inflow), ("mu", mu)) if v is not None}
    if alpha_s is not None:
        upd["controls_deg"] = case.flight.controls_deg.model_copy(update={"alpha_s": alpha_s})
    return case.model_copy(update={"flight": case.flight.model_copy(update=upd)}) if upd else case


def run(case, channels, settings, mu, executor=None, workers=1):
    t0 = time.perf_counter()
    r = multicyclic_control(case, tuple(channels), settings, mu=mu, executor=executor,
                            workers=workers)
    return r, time.perf_counter() - t0


def run_study(case, runs, mu, executor=None, workers=1):
    """Several controllers at one flight condition as one study (shared baseline and
    identification trims, closed loops side by side): [(result, seconds from the study's
    start to that run's end)], and the study's wall time."""
    t0 = time.perf_counter()
    rs = multicyclic_study(case, [(tuple(ch), st) for ch, st in runs], mu=mu, executor=executor,
                           workers=workers)
    return [(r, r.timings["total"]) for r in rs], time.perf_counter() - t0


def flap_summary(r) -> str:
    parts = []
    for i, terms in sorted(r.flap_harmonics_deg().items()):
        parts.append(f"flap {i}: max {math.degrees(r.controlled.flap_max[i]):.2f} deg, phase "
                     + ", ".join(f"{n}/rev {math.degrees(math.atan2(s, c)):.0f} deg"
                                 for n, (c, s) in sorted(terms.items())))
    return "; ".join(parts)


__all__ = ["case_with", "with_flight", "run", "run_study", "flap_summary", "Channel",
           "ControlSettings", "DOCS"]


def write_study(name: str, lines: list[str]) -> Path:
    """docs/studies/<name>.md from the table lines (the directory made if missing)."""
    out = DOCS / "studies" / f"{name}.md"
    out.parent.mkdir(exist_ok=True)
    out.write_text("\n".join(lines))
    return out
