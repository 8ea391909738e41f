"""Linear-kernel ridge regression solved in the primal (docs/method.md section 7, step 4).

The paper minimises 1/2 sum_i (c_i - w^T Phi_i)^2 + 1/2 lambda ||w||^2 (kernel ridge
regression with a linear kernel). With a linear kernel K = Phi Phi^T, the dual solution
alpha = (K + lambda I)^-1 c, w = Phi^T alpha equals the primal one
w = (Phi^T Phi + lambda I)^-1 Phi^T c (push-through identity), and the primal system
is only D x D (D = 4 N_rays, small) instead of N x N.

Bias: with ``fit_intercept=True`` (default) an unregularised intercept b is fitted
by centring: Phi_c = Phi - mean(Phi), c_c = c - mean(c); w solves the ridge system on
the centred data and b = mean(c) - mean(Phi)^T w; predict returns Phi w + b. Without
it the penalty covers everything and a cluster whose features are far from 0 is
shrunk toward cost 0 (what sklearn's KernelRidge, used by the authors, does).
The D x D system is symmetric positive definite for lambda > 0 and is solved by a
Cholesky factorisation (scipy.linalg.cho_solve); Phi is promoted to float64 first.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import linalg

from nerf_nav.errors import InputError


class LinearKRR:
    """Linear-kernel ridge regression; fitted state ends in ``_`` (sklearn style).

    Args:
        lambda_: ridge penalty lambda (> 0) [cost units^2 per feature unit^2].
        fit_intercept: fit an unregularised bias by centring (see module docstring).
    """

    def __init__(self, lambda_: float = 1.0, fit_intercept: bool = True) -> None:
        if not (isinstance(lambda_, (int, float)) and math.isfinite(lambda_) and lambda_ > 0):
            raise InputError(f"LinearKRR.lambda_={lambda_!r}: must be finite and > 0")
        self.lambda_ = lambda_
        self.fit_intercept = fit_intercept

    def fit(self, Phi: np.ndarray, c: np.ndarray) -> "LinearKRR":
        """Fit on features Phi (N, D) and targets c (N,).

        Raises:
            InputError: shape mismatch, N == 0, or NaN/inf.
        """
        x = np.asarray(Phi, dtype=np.float64)
        y = np.asarray(c, dtype=np.float64)
        if x.ndim != 2 or y.ndim != 1 or x.shape[0] != y.shape[0] or x.shape[0] == 0:
            raise InputError(f"fit: need Phi (N, D) and c (N,) with N >= 1, got {x.shape} and {y.shape}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise InputError("fit: Phi or c holds NaN/inf")
        if self.fit_intercept:
            x_mean = x.mean(axis=0)
            y_mean = float(y.mean())
            xc = x - x_mean
            yc = y - y_mean
        else:
            x_mean = np.zeros(x.shape[1])
            y_mean = 0.0
            xc, yc = x, y
        a = xc.T @ xc
        a[np.diag_indices_from(a)] += self.lambda_
        w = linalg.cho_solve(linalg.cho_factor(a, lower=True, check_finite=False), xc.T @ yc, check_finite=False)
        self.coef_ = w
        self.intercept_ = y_mean - float(x_mean @ w)
        self.n_features_in_ = x.shape[1]
        return self

    def predict(self, Phi: np.ndarray) -> np.ndarray:
        """(M, D) features -> (M,) float64 predictions w^T Phi + b.

        Raises:
            InputError: not fitted yet, or the feature dimension differs from fit.
        """
        if not hasattr(self, "coef_"):
            raise InputError("LinearKRR.predict called before fit")
        x = np.asarray(Phi)
        if x.ndim != 2 or x.shape[1] != self.n_features_in_:
            raise InputError(f"predict: need (M, {self.n_features_in_}) features, got {x.shape}")
        if x.dtype == np.float32:  # keep big float32 rasters float32 (speed); small error, documented
            return (x @ self.coef_.astype(np.float32)).astype(np.float64) + self.intercept_
        return np.asarray(x, dtype=np.float64) @ self.coef_ + self.intercept_
