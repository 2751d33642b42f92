"""The faster trim path (stacked finite-difference tangent, the tangent held as its inverse,
the residual scale reused between responses, the rigid start's vehicle-only columns)
converges to the same trim: the default-tolerance trim agrees with a tight-tolerance one
(trim and time-FE tolerances 1e-11, the tangent at every Gauss time) to the trim tolerance.
docs/validation.md Sec. 2.6 compares both with the engine before these changes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from activerotor.case import load_case
from activerotor.response.forward import ResponseOptions
from activerotor.trim.elastic import trim

from conftest import EXAMPLES


@pytest.fixture(scope="module")
def trims():
    case = load_case(EXAMPLES / "hingeless.yaml")
    default = trim(case, mu=0.35, inflow="drees")
    tight_opts = dataclasses.replace(ResponseOptions.from_case(case), tol=1e-11,
                                     tangent_stride=1)
    tight = trim(case, mu=0.35, inflow="drees", options=tight_opts, tol=1e-11)
    return default, tight


def test_default_trim_is_the_tight_trim_to_the_trim_tolerance(trims):
    default, tight = trims
    assert default.converged and tight.converged
    # the trim's step criterion is 1e-5 rad on each control
    np.testing.assert_allclose(default.controls.vector(), tight.controls.vector(), rtol=0,
                               atol=1e-5)
    # hub loads (measured: 1.2e-5 and 4e-6 relative): steady to 1e-5 of the largest (the
    # thrust), the 4/rev amplitudes to 1e-4 relative
    hd, ht = default.response.hub, tight.response.hub
    scale = np.max(np.abs(ht.steady))
    np.testing.assert_allclose(hd.steady, ht.steady, rtol=0, atol=1e-5 * scale)
    np.testing.assert_allclose(hd.vibratory, ht.vibratory, rtol=1e-4, atol=0)


def test_tight_trim_is_converged_tightly(trims):
    _, tight = trims
    assert tight.residual_history[-1] <= 1e-11
