"""Labelled results (xarray) with provenance, and their netCDF files.

Every variable has a ``units`` attribute: "1" for the nondimensional values of the solver, with a
``description`` naming their Table 2.1 unit (Kim 2005, Sec. 2.1.3), and "N", "N m", "kW" for the
SI values computed from the case's R, Omega and m0 (:mod:`activerotor.units`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
import yaml

from activerotor._version import __version__
from activerotor import units as _units
from activerotor.response.aeroelastic import ForwardFlightModel
from activerotor.response.harmonics import fourier_coefficients

COMPONENTS = list(_units.COMPONENTS)
UNITS = "nondimensional, Kim (2005) Table 2.1: forces m0 Omega^2 R^2, moments m0 Omega^2 R^3"


def _nd(description: str, **extra: str) -> dict[str, str]:
    """Attributes of a nondimensional variable: units "1" and what it was divided by."""
    return {"units": "1", "description": f"nondimensional, {description}", **extra}


_LOADS_ND = _nd("Table 2.1: forces Fx, Fy, Fz by m0 Omega^2 R^2, moments Mx, My, Mz by "
                "m0 Omega^2 R^3")
_MOMENT_ND = "Table 2.1 (m0 Omega^2 R^3)"


def trim_dataset(result, n_harmonics: int = 12, case=None) -> xr.Dataset:
    """xarray Dataset of a :class:`activerotor.trim.elastic.TrimResult`.

    Dimensions: ``psi`` (deg, uniform), ``r`` (r/R stations of the spanwise moments), ``x_aero``
    (aerodynamic quadrature points), ``harmonic``, ``component`` (Fx ... Mz), ``control``, and
    ``force`` (Fx, Fy, Fz) / ``moment`` (Mx, My, Mz) for the SI loads.  With the ``case``
    (default: the model's case, if it keeps one) the SI variables are added: hub and root
    forces (N) and moments (N m), blade moments (N m), thrust (N), shaft torque (N m) and power
    (kW).
    """
    resp = result.response
    L = resp.loads
    hub = resp.hub
    nh = min(n_harmonics, (L.psi.size - 1) // 2)
    a, b = fourier_coefficients(hub.loads, nh)
    ra, rb = fourier_coefficients(L.root, nh)
    psi_deg = np.degrees(L.psi)
    controls = result.controls.degrees()
    ds = xr.Dataset(
        data_vars={
            "controls": ("control", np.array(list(controls.values())),
                         {"units": "deg"}),
            "tip_lag": ("psi", L.tip_lag, _nd("by R", long_name="tip lag deflection v/R")),
            "tip_flap": ("psi", L.tip_flap, _nd("by R", long_name="tip flap deflection w/R")),
            "tip_twist": ("psi", np.degrees(L.tip_twist), {"long_name": "tip elastic twist",
                                                           "units": "deg"}),
            "root_loads": (("psi", "component"), L.root,
                           {**_LOADS_ND,
                            "long_name": "blade 1 root loads on the hub, rotating blade frame"}),
            "root_loads_cos": (("harmonic", "component"), ra, _LOADS_ND),
            "root_loads_sin": (("harmonic", "component"), rb, _LOADS_ND),
            "hub_loads": (("psi", "component"), hub.loads,
                          {**_LOADS_ND,
                           "long_name": "fixed-frame hub loads summed over the blades "
                                        "(x aft, y starboard, z up)"}),
            "hub_loads_cos": (("harmonic", "component"), a, _LOADS_ND),
            "hub_loads_sin": (("harmonic", "component"), b, _LOADS_ND),
            "flap_moment": (("psi", "r"), L.flap_moment,
                            _nd(_MOMENT_ND, long_name="flapwise bending moment (curvature method)")),
            "flap_moment_force_summation": (("psi", "r"), L.flap_moment_fs, _nd(_MOMENT_ND)),
            "lag_moment": (("psi", "r"), L.lag_moment,
                           _nd(_MOMENT_ND, long_name="lagwise bending moment (curvature method)")),
            "lag_moment_force_summation": (("psi", "r"), L.lag_moment_fs, _nd(_MOMENT_ND)),
            "torsion_moment": (("psi", "r"), L.torsion_moment, _nd(_MOMENT_ND)),
            "angle_of_attack": (("psi", "x_aero"), np.degrees(L.alpha), {"units": "deg"}),
            "normal_airload": (("psi", "x_aero"), L.lift, _nd("Table 2.1 (m0 Omega^2 R)")),
            "trim_residual_history": ("trim_iteration", np.array(result.residual_history or [0.0]),
                                      _nd("trim residual in coefficient form (rho pi R^2 (Omega R)^2)")),
        },
        coords={"psi": ("psi", psi_deg, {"units": "deg", "long_name": "azimuth of blade 1"}),
                "r": ("r", L.stations, _nd("by R", long_name="r/R")),
                "x_aero": ("x_aero", L.x_aero, _nd("by R", long_name="r/R")),
                "harmonic": ("harmonic", np.arange(nh + 1), {"units": "per rev"}),
                "component": ("component", COMPONENTS),
                "control": ("control", list(controls.keys()))},
    )
    if L.flap_hinge_moment is not None:
        ds = ds.assign_coords(flap=("flap", np.arange(L.flap_hinge_moment.shape[1])))
        ds["flap_deflection"] = (("psi", "flap"), np.degrees(L.flap_deflection),
                                 {"units": "deg", "long_name": "flap deflection, trailing edge "
                                                               "down positive"})
        ds["flap_hinge_moment"] = (("psi", "flap"), L.flap_hinge_moment,
                                   _nd(_MOMENT_ND, long_name="flap hinge moment (inertial + "
                                       "aerodynamic), trailing edge down positive"))
        ds["flap_hinge_moment_aero"] = (("psi", "flap"), L.flap_hinge_moment_aero,
                                        _nd(_MOMENT_ND))
    if L.pitch_link_force is not None:
        ds["pitch_link_force"] = ("psi", L.pitch_link_force,
                                  _nd("Table 2.1 (m0 Omega^2 R^2)", long_name="pitch-link "
                                      "axial load, tension positive"))
    extra = resp.inflow.dataset_variables()     # a free wake: geometry, inflow, miss distance
    if extra is not None:
        wv, wc = extra
        ds = ds.assign_coords(wc)
        for k, v in wv.items():
            ds[k] = v
    ffm = resp.model
    if case is None and isinstance(ffm, ForwardFlightModel):   # another PeriodicModel: no case
        case = ffm.case
    if case is not None:
        _add_si(ds, result, case)
    ds.attrs.update({
        "title": f"activerotor forward-flight solution: {result.case}",
        "activerotor_version": __version__,
        "source": "Kim (2005) formulation, Sec. 2.3-2.5; see docs/forward_flight.md",
        "case": result.case,
        "trim": result.mode, "inflow": result.inflow, "mu": float(result.mu),
        "n_blades": int(hub.n_blades),
        "converged": int(result.converged), "iterations": int(result.iterations),
        "CT": float(result.CT), "power_coefficient": float(result.power_coefficient),
        "vibration_index": float(hub.vibration_index),
        "vibration_index_with_My": float(hub.vibration_index_with_my),
        "modes": json.dumps([{"kind": m.kind, "order": m.order,
                              "frequency_per_rev": m.frequency_per_rev} for m in ffm.modes]),
        "beam_elements": int(ffm.model.n_elements),
        "time_elements": int(resp.solution.mesh.n_elements),
        "response_newton_iterations": int(resp.solution.iterations),
        "responses_solved": int(result.responses_solved),
        "units": UNITS,
    })
    return ds


def _add_si(ds: xr.Dataset, result, case) -> None:
    """SI variables from the Table 2.1 scales of ``case`` (activerotor.units)."""
    sc = _units.Scales.from_case(case)
    fcoord = {"force": ("force", list(_units.FORCE_COMPONENTS)),
              "moment": ("moment", list(_units.MOMENT_COMPONENTS))}
    ds.coords.update(fcoord)
    si: dict[str, tuple[Any, Any, dict[str, Any]]] = {}
    for name in ("hub_loads", "hub_loads_cos", "hub_loads_sin", "root_loads", "root_loads_cos",
                 "root_loads_sin"):
        v = ds[name]
        dim0 = v.dims[0]
        x = _units.si_hub_loads(sc, v.values)
        base = {k: val for k, val in v.attrs.items() if k == "long_name"}
        src = f"{name} times m0 Omega^2 R^2 (m0 = {sc.m0:.6g} kg/m, {sc.m0_source})"
        si[f"{name}_force_N"] = ((dim0, "force"), x[:, :3],
                                 {**base, "units": "N", "description": src})
        si[f"{name}_moment_N_m"] = ((dim0, "moment"), x[:, 3:],
                                    {**base, "units": "N m",
                                     "description": src.replace("R^2", "R^3")})
    if "pitch_link_force" in ds:
        si["pitch_link_force_N"] = ("psi", ds["pitch_link_force"].values * sc.force,
                                    {"long_name": "pitch-link axial load, tension positive",
                                     "units": "N",
                                     "description": "pitch_link_force times m0 Omega^2 R^2"})
    for name in ("flap_moment", "lag_moment", "torsion_moment", "flap_moment_force_summation",
                 "lag_moment_force_summation"):
        v = ds[name]
        si[f"{name}_N_m"] = (v.dims, v.values * sc.moment,
                             {**{k: a for k, a in v.attrs.items() if k == "long_name"},
                              "units": "N m",
                              "description": f"{name} times m0 Omega^2 R^3"})
    steady = ds["hub_loads_cos"].sel(harmonic=0).values
    torque = -float(steady[5]) * sc.moment
    si["thrust_N"] = ((), float(steady[2]) * sc.force,
                      {"units": "N", "description": "0/rev hub force F_z (up)"})
    si["shaft_torque_N_m"] = ((), torque, {"units": "N m",
                                           "description": "engine torque Q = -M_z, 0/rev"})
    si["power_kW"] = ((), torque * sc.Omega / 1000.0,
                      {"units": "kW", "description": "shaft power Q Omega"})
    si["CT"] = ((), float(result.CT), _nd("thrust coefficient T / (rho pi R^2 (Omega R)^2), "
                                          "C = 3 sigma a F / (gamma N_b)"))
    si["power_coefficient"] = ((), float(result.power_coefficient),
                               _nd("C_P = C_Q, P / (rho pi R^2 (Omega R)^3)"))
    ds.update(si)
    ds.attrs.update({"R_m": sc.R, "Omega_rad_s": sc.Omega, "m0_kg_per_m": sc.m0,
                     "m0_source": sc.m0_source, "rho_kg_m3": sc.rho,
                     "force_scale_N": sc.force, "moment_scale_N_m": sc.moment})


def write_netcdf(ds: xr.Dataset, path: str | Path, case=None) -> Path:
    """Write ``ds`` (netCDF3 through scipy, no extra dependency); the case is embedded as YAML."""
    out = Path(path)
    ds = ds.copy()
    if case is not None:
        ds.attrs["case_yaml"] = yaml.safe_dump(case.model_dump(mode="json"), sort_keys=False)
    tmp = out.with_suffix(out.suffix + ".part")
    ds.to_netcdf(tmp, engine="scipy")
    tmp.replace(out)
    return out

