"""The hex lattice's closed-form E and nu against an independent numerical lattice sum."""

import math

import numpy as np
import pytest

from slt_cli.errors import InputError
from slt_cli.theory.lattice import POROSITY, hex_elastic


def _numerical(E_c, kk, R=1.3e-3):
    """Stiffness tensor from the six bonds of one disk (each shared by two), then the free-side E, nu."""
    kn, ks = E_c * (2 * R) / (2 * R), E_c / kk
    area = 2.0 * math.sqrt(3.0) * R * R
    C = np.zeros((2, 2, 2, 2))
    for k in range(6):
        th = k * math.pi / 3 + 0.37      # any rotation of the lattice: isotropy
        n = np.array([math.cos(th), math.sin(th)])
        t = np.array([-n[1], n[0]])
        d = 2 * R * n
        C += 0.5 / area * (kn * np.einsum("i,j,k,l->ijkl", n, d, n, d)
                           + ks * np.einsum("i,j,k,l->ijkl", t, d, t, d))
    # Voigt (xx, yy, xy) with the strain's symmetric part: uniaxial stress along y
    def stress(eps):
        return np.einsum("ijkl,kl->ij", C, eps)
    A = np.zeros((3, 3))
    basis = [np.array([[1, 0], [0, 0]]), np.array([[0, 0], [0, 1]]), np.array([[0, .5], [.5, 0]])]
    for c, e in enumerate(basis):
        s = stress(e)
        A[:, c] = [s[0, 0], s[1, 1], s[0, 1]]
    S = np.linalg.inv(A)
    eps = S @ np.array([0.0, 1.0, 0.0])
    return 1.0 / eps[1], -eps[0] / eps[1]


@pytest.mark.parametrize("kk", [1.0, 1.5, 2.172, 3.5, 11.0])
def test_closed_form_matches_the_lattice_sum(kk):
    E, nu = _numerical(10e9, kk)
    got = hex_elastic(10e9, kk)
    assert got["E"] == pytest.approx(E, rel=1e-12)
    assert got["nu"] == pytest.approx(nu, rel=1e-9, abs=1e-12)
    assert got["E"] == pytest.approx(2 * math.sqrt(3) * 10e9 * (kk + 1) / (3 * kk + 1), rel=1e-12)
    assert got["nu"] == pytest.approx((kk - 1) / (3 * kk + 1), abs=1e-12)


def test_values_and_bad_input():
    assert hex_elastic(1.0, 3.5)["E"] == pytest.approx(1.35552, abs=1e-5)
    assert hex_elastic(1.0, 1.5)["nu"] == pytest.approx(1 / 11, abs=1e-12)
    assert POROSITY == pytest.approx(0.0931, abs=1e-4)
    with pytest.raises(InputError, match="kk"):
        hex_elastic(1e10, 0.0)
