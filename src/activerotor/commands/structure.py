"""Sub-commands ``validate``, ``modes`` and ``fanplot``."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from activerotor import limits
from activerotor.commands._common import (check_elements, check_pitch, check_range, finite_float,
                                          load_rotor_case)
from activerotor.errors import InputError
from activerotor.io_atomic import (atomic_output_dir, atomic_output_file, check_output_dir,
                                   check_output_file)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="check a rotor, RAS or ground-resonance case file")
    p.add_argument("case", help="YAML case file (rotor, RAS with kind: actuator | circuit, or "
                                "ground_resonance)")
    p.set_defaults(func=_validate)

    p = sub.add_parser("modes", help="coupled rotating natural frequencies and mode shapes")
    p.add_argument("case", help="YAML case file")
    p.add_argument("--pitch-deg", type=finite_float, default=None,
                   help="collective pitch theta_75 in deg (default 0)")
    p.add_argument("--elements", type=int, default=None, help="override blade.elements")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="write modes.json, mode_shapes.png and fanplot.png to DIR")
    p.set_defaults(func=_modes)

    p = sub.add_parser("fanplot", help="fan plot of frequencies over rotor speed")
    p.add_argument("case", help="YAML case file")
    p.add_argument("-o", "--output", required=True, metavar="FILE.png")
    p.add_argument("--pitch-deg", type=finite_float, default=None)
    p.add_argument("--elements", type=int, default=None)
    p.add_argument("--max-speed", type=finite_float, default=1.2, help="largest Omega/Omega_ref")
    p.add_argument("--points", type=int, default=25)
    p.set_defaults(func=_fanplot)


def _validate(args: argparse.Namespace) -> int:
    from activerotor.case import case_warnings, parse_case
    from activerotor.yaml_input import read_yaml
    data = read_yaml(args.case, "case")
    from activerotor.stability.ground import is_ground_resonance_case, parse_ground_case
    if is_ground_resonance_case(data):  # the case of `stability` (it was refused here)
        model = parse_ground_case(data, str(args.case))
        print(f"{args.case}: valid (ground-resonance case, {model.blades} blades)")
        return 0
    if isinstance(data, dict) and "kind" in data and "schema_version" not in data:
        from activerotor.actuators.piezo.cases import ActuatorCase, build_actuator, case_from_dict
        ras = case_from_dict(data, where=Path(args.case).name)
        if isinstance(ras, ActuatorCase):
            build_actuator(ras)  # the tuning target and stiffness checks
        print(f"{args.case}: valid (RAS case, kind {ras.kind})")
        return 0
    case = parse_case(data, source=str(args.case))
    if case.blade.section is not None:  # the checks of the section analysis (response/twist)
        from activerotor.structure.active_section import analyze, section_from_spec
        analyze(section_from_spec(case.blade.section))
    for warning in case_warnings(case):
        print(f"activerotor: {warning}", file=sys.stderr)
    print(f"{args.case}: valid (schema_version {case.schema_version}, {case.rotor.hub.type} "
          f"rotor, {case.rotor.blades} blades, {len(case.flaps)} flap(s))")
    return 0


def _modes(args: argparse.Namespace) -> int:
    from activerotor.structure.modes import modes
    check_elements(args.elements)
    check_pitch(args.pitch_deg)
    if args.out:
        check_output_dir(args.out)
    case = load_rotor_case(args.case)
    res = modes(case, pitch_deg=args.pitch_deg, elements=args.elements)
    data = res.as_dict()
    if args.out:
        with atomic_output_dir(args.out, command="modes", case=str(args.case)) as tmp:
            write_modes_outputs(case, tmp, args.pitch_deg, args.elements, res)
    if args.json:
        print(json.dumps(data))
        return 0
    print(f"{case.name}: {case.rotor.hub.type} blade, {res.model.n_elements} elements, "
          f"theta_75 = {res.pitch_deg:g} deg (frequencies in /rev)")
    print(f"{'#':>3} {'kind':<8} {'order':>5} {'freq /rev':>11}   flap   lag    torsion")
    for m in res.modes[:12]:
        e = m.energy_fraction
        print(f"{m.index:>3} {m.kind:<8} {m.order:>5} {m.frequency_per_rev:>11.5f}   "
              f"{e['flap']:.3f}  {e['lag']:.3f}  {e['torsion']:.3f}")
    if args.out:
        print(f"wrote {Path(args.out) / 'modes.json'}, {Path(args.out) / 'mode_shapes.png'}, "
              f"{Path(args.out) / 'fanplot.png'}")
    return 0


def write_modes_outputs(case, out: Path, pitch_deg: float | None = None,
                        elements: int | None = None, res=None) -> list[Path]:
    """Write modes.json, mode_shapes.png and fanplot.png of ``case`` to the directory ``out``."""
    from activerotor import plots
    from activerotor.structure.modes import fan_plot_data, modes
    out.mkdir(parents=True, exist_ok=True)
    res = res or modes(case, pitch_deg=pitch_deg, elements=elements)
    fan = fan_plot_data(case, pitch_deg=pitch_deg, elements=elements)
    files = [out / "modes.json", out / "mode_shapes.png", out / "fanplot.png"]
    plots.mode_shape_plot(res, files[1])
    plots.fan_plot(fan, files[2], title=f"{case.name}: fan plot")
    files[0].write_text(json.dumps(res.as_dict(), indent=2) + "\n")
    return files


def _fanplot(args: argparse.Namespace) -> int:
    import numpy as np
    from activerotor.structure.modes import fan_plot_data
    check_elements(args.elements)
    check_pitch(args.pitch_deg)
    out = check_output_file(args.output, "--output")
    if not (math.isfinite(args.max_speed) and 0 < args.max_speed <= limits.FAN_SPEED_MAX):
        raise InputError("--max-speed", args.max_speed,
                         f"a speed ratio in (0, {limits.FAN_SPEED_MAX:g}]")
    check_range("--points", args.points, *limits.FAN_POINTS, "an integer")
    case = load_rotor_case(args.case)
    data = fan_plot_data(case, np.linspace(0.0, args.max_speed, args.points),
                         pitch_deg=args.pitch_deg, elements=args.elements)
    from activerotor import plots
    with atomic_output_file(out, "--output") as tmp:
        plots.fan_plot(data, tmp, title=f"{case.name}: fan plot")
    print(f"wrote {out}", file=sys.stdout)
    return 0
