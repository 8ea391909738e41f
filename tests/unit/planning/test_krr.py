"""Linear KRR: recovery of a linear cost, primal == dual, fit-before-predict."""
import numpy as np
import pytest

from nerf_nav.errors import InputError
from nerf_nav.planning.krr import LinearKRR
from support.reference_solvers import dual_krr_reference


def test_krr_recovers_known_linear_cost():
    rng = np.random.default_rng(0)
    phi = rng.standard_normal((500, 16))
    w = rng.standard_normal(16)
    c = phi @ w + 3.0
    m = LinearKRR(1e-6).fit(phi, c)
    assert np.allclose(m.coef_, w, atol=1e-6) and m.intercept_ == pytest.approx(3.0, abs=1e-6)
    test = rng.standard_normal((50, 16))
    assert np.allclose(m.predict(test), test @ w + 3.0, atol=1e-5)


@pytest.mark.parametrize("fit_intercept", [True, False])
@pytest.mark.parametrize("n", [5, 40])  # fewer and more samples than features
def test_krr_primal_equals_dual(fit_intercept, n):
    rng = np.random.default_rng(n)
    phi = rng.uniform(0, 1, (n, 12)) + 5.0
    c = rng.uniform(0, 4, n)
    m = LinearKRR(0.7, fit_intercept).fit(phi, c)
    w, b = dual_krr_reference(phi, c, 0.7, fit_intercept)
    assert np.allclose(m.coef_, w, rtol=1e-8, atol=1e-10)
    assert m.intercept_ == pytest.approx(b, rel=1e-8, abs=1e-10)


def test_krr_float32_predict_close_to_float64():
    rng = np.random.default_rng(1)
    phi = rng.uniform(0, 1, (100, 8))
    m = LinearKRR(1.0).fit(phi, phi.sum(1))
    assert np.allclose(m.predict(phi.astype(np.float32)), m.predict(phi), atol=1e-5)


def test_krr_predict_before_fit_and_bad_input():
    with pytest.raises(InputError, match="before fit"):
        LinearKRR().predict(np.zeros((2, 3)))
    with pytest.raises(InputError):
        LinearKRR(0.0)
    with pytest.raises(InputError):
        LinearKRR().fit(np.zeros((3, 2)), np.zeros(4))
    with pytest.raises(InputError):
        LinearKRR().fit(np.full((3, 2), np.nan), np.zeros(3))
    m = LinearKRR().fit(np.zeros((3, 2)), np.zeros(3))
    with pytest.raises(InputError):
        m.predict(np.zeros((1, 3)))
