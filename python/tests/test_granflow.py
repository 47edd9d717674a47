#!/usr/bin/python3
"""The Python module against independent truths (Debian's /usr/bin/python3, numpy, scipy):
the coefficients as the Gaussian averages of Savage (1998) (2.32) integrated here over the unit
sphere with scipy, and the closures of §2 written out from the paper's equations. Never the C++
outputs."""
import math

import numpy as np
import pytest
from scipy import integrate

import granflow


def sphere_average(f):
    """<f(u)> over the unit sphere, by scipy's adaptive quadrature in (theta, phi)."""
    val, _ = integrate.dblquad(lambda t, p: f(np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)) * np.sin(t),
                               0, 2 * np.pi, 0, np.pi, epsabs=1e-14, epsrel=1e-12)
    return val / (4 * np.pi)


def coefficients_by_quadrature(phi_deg):
    """A, A_normal, B, D: in the eigenbasis of the yield form Delta^2 = sum lam_i w_i^2 with
    lam = (2, 2 sin^2 phi, 4 sin^2 phi) and w ~ N(0, I) (2.30 with the implementation notes);
    M_j = <w_j^2/Delta(w)> = E[r] <u_j^2/Delta(u)>, D = E[Delta] = E[r] <Delta(u)>, E[r] = 2 sqrt(2/pi);
    B = M_1, A_normal = M_2 sin^2 phi, A = M_3 sin^2 phi."""
    s2 = math.sin(math.radians(phi_deg)) ** 2
    lam = (2.0, 2.0 * s2, 4.0 * s2)
    delta = lambda x, y, z: np.sqrt(lam[0] * x * x + lam[1] * y * y + lam[2] * z * z)
    er = 2 * math.sqrt(2 / math.pi)
    M = [er * sphere_average(lambda x, y, z, j=j: (x, y, z)[j] ** 2 / delta(x, y, z)) for j in range(3)]
    D = er * sphere_average(delta)
    return {"A": M[2] * s2, "A_normal": M[1] * s2, "B": M[0], "D": D}


@pytest.mark.parametrize("phi", [20.0, 33.3, 45.0, 90.0])
@pytest.mark.parametrize("source", ["table", "exact"])
def test_coefficients_are_the_gaussian_averages(phi, source):
    want = coefficients_by_quadrature(phi)
    got = granflow.coefficients(phi, source=source)
    for k, v in want.items():
        assert isinstance(got[k], float)
        assert got[k] == pytest.approx(v, rel=1e-9), k
        assert 0 <= got["error"][k] < 1e-9 * v  # the estimate is an estimate of a small error


def test_coefficients_are_batch_first_with_numpy_in_and_out():
    phi = np.array([[20.0, 30.0], [45.0, 90.0]])
    got = granflow.coefficients(phi)
    assert isinstance(got["A"], np.ndarray) and got["A"].shape == (2, 2)
    for i, p in np.ndenumerate(phi):
        assert got["D"][i] == granflow.coefficients(float(p))["D"]
    # (3.5): the simple-shear stress ratio (AD)^1/2 is 0.33784 at 20 deg, below sin(20 deg) = 0.34202
    assert math.sqrt(got["A"][0, 0] * got["D"][0, 0]) == pytest.approx(0.337836, abs=1e-6)


def G_savage(nu, nu_inf):
    """(2.46)."""
    return nu * (16 - 7 * nu) / (16 * (1 - nu / nu_inf) ** 2)


def test_closures_are_the_papers_equations():
    nu = np.array([0.76, 0.8, 0.85, 0.89])
    T = np.array([1e-4, 1e-3, 0.1, 2.0])
    mat = {"phi_deg": 20.0, "rho_s": 2500.0, "d": 0.002, "nu0": 0.75, "nu_inf": 0.9, "a0": 10.0}
    got = granflow.closures(mat, {"beta": 0.25, "conductivity_ratio": 4.0}, nu, T)
    A, D = (coefficients_by_quadrature(20.0)[k] for k in ("A", "D"))
    G = G_savage(nu, 0.9)
    a = 10.0 * np.log((0.9 - 0.75) / (0.9 - nu)) + 2500.0 * nu * (1 + 2 * G) * T  # (2.43)-(2.47)
    mu = a * A * 0.002 / (0.25 * np.sqrt(T))                                          # (2.49)
    gamma = a * 0.25 * np.sqrt(T) * D / 0.002                                         # (2.54)
    np.testing.assert_allclose(got["a"], a, rtol=1e-12)
    np.testing.assert_allclose(got["mu"], mu, rtol=1e-9)
    np.testing.assert_allclose(got["k"], 4.0 * mu, rtol=1e-9)
    np.testing.assert_allclose(got["gamma"], gamma, rtol=1e-9)
    one = granflow.closures(mat, {}, 0.85, 0.1)  # scalars in, floats out; a scalar T broadcasts
    assert isinstance(one["a"], float) and one["a"] == pytest.approx(got["a"][2], rel=1e-15)
    assert granflow.closures(mat, {}, nu, 0.1)["a"].shape == (4,)


def test_errors_are_value_errors_with_the_key_value_and_range():
    with pytest.raises(granflow.Error) as e:
        granflow.coefficients(0.001)
    assert isinstance(e.value, ValueError)
    assert e.value.kind == "BadInput"
    assert e.value.key == "phi_deg[0]" and "0.001" in e.value.value and "90" in e.value.allowed  # the element
    with pytest.raises(granflow.Error) as e:
        granflow.closures({"rho_s": -1.0}, {}, 0.8, 1e-3)
    assert e.value.key == "material.rho_s" and e.value.value == "-1"
    with pytest.raises(granflow.Error) as e:
        granflow.closures({"density": 1.0}, {}, 0.8, 1e-3)
    assert e.value.key == "material.density"
    with pytest.raises(granflow.Error) as e:
        granflow.coefficients(20.0, table="/nowhere/table.h5")
    assert e.value.kind == "BadTable" and e.value.key is None


def test_the_shipped_table_is_found():
    assert granflow.find_table().endswith("savage1998.h5")
    assert granflow.find_full_table().endswith("full-average.h5")
