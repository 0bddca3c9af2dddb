"""Response-surface fits of a ride metric over spring stiffness k_s and damping C_s (the paper's
eqs. 38-47): the paper's polynomial without linear terms and the full quadratic beside it.

The paper's f = a1·k_s² + a2·C_s² + a3·k_s·C_s + b (eq. 38) has no linear terms, so its
gradient (eqs. 40-41) vanishes only at (0, 0) unless its quadratic form is singular: its
"critical point" never lies in a tested range. The full quadratic is fitted beside it, with R²
of both, the stationary point, the Hessian's eigenvalues (minimum / saddle / maximum), whether
the point is inside the box, and the best point in the box. Least squares by
``numpy.linalg.lstsq`` (eq. 47 without the explicit inverse).

Examples
--------
>>> import numpy as np
>>> k, c = np.meshgrid([0.8, 0.9, 1.0, 1.1, 1.2], [0.8, 0.9, 1.0, 1.1, 1.2])
>>> y = (k.ravel() - 1.0) ** 2 + (c.ravel() - 0.9) ** 2 + 2.0
>>> fit = fit_full_quadratic(k.ravel(), c.ravel(), y, 1.0, 1.0)
>>> fit.verdict, round(fit.r_squared, 6)
('minimum', 1.0)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["SurfaceFit", "ResponseSurface", "fit_paper_polynomial", "fit_full_quadratic"]


@dataclass(frozen=True)
class SurfaceFit:
    """A least-squares polynomial in (k_s, C_s) fitted to the 25 runs.

    Attributes
    ----------
    model : str
        "paper (eq. 38)" or "full quadratic".
    terms : tuple of str
        Names of the coefficients, e.g. ("k_s²", "C_s²", "k_s·C_s", "1").
    coefficients : tuple of float
        In SI units (k_s in N/m, C_s in N·s/m).
    r_squared : float
    stationary_point : tuple of float or None
        (k_s, C_s) where the gradient vanishes; None when the Hessian is singular.
    hessian_eigenvalues : tuple of float
        Of the Hessian in relative coordinates (k_s/k_s0, C_s/C_s0), metric units per 1².
    verdict : str
        "minimum", "maximum", "saddle" or "degenerate".
    inside_box : bool
        Whether the stationary point lies in the tested ±20 % box.
    best_in_box : tuple of float
        (k_s, C_s, predicted value) minimising the fit over the box.
    best_on_boundary : bool
        Whether that best point lies on the box's edge.
    """

    model: str
    terms: tuple[str, ...]
    coefficients: tuple[float, ...]
    r_squared: float
    stationary_point: tuple[float, float] | None
    hessian_eigenvalues: tuple[float, float]
    verdict: str
    inside_box: bool
    best_in_box: tuple[float, float, float]
    best_on_boundary: bool


def _r2(y: np.ndarray, fit: np.ndarray) -> float:
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum((y - fit) ** 2)) / ss_tot if ss_tot > 0 else 1.0


def _verdict(eig: np.ndarray, scale: float) -> str:
    tol = 1e-9 * max(scale, 1e-300)
    if np.all(eig > tol):
        return "minimum"
    if np.all(eig < -tol):
        return "maximum"
    if np.any(np.abs(eig) <= tol):
        return "degenerate"
    return "saddle"


def _best_in_box(predict: Callable[[np.ndarray, np.ndarray], np.ndarray],
                 box: tuple[float, float]) -> tuple[float, float, float, bool]:
    g = np.linspace(box[0], box[1], 201)
    u, v = np.meshgrid(g, g, indexing="ij")
    values = predict(u, v)
    i, j = np.unravel_index(int(np.argmin(values)), values.shape)
    edge = i in (0, g.size - 1) or j in (0, g.size - 1)
    return float(u[i, j]), float(v[i, j]), float(values[i, j]), bool(edge)


def fit_paper_polynomial(k_s: np.ndarray, C_s: np.ndarray, y: np.ndarray, k0: float,
                         c0: float, box: tuple[float, float] = (0.8, 1.2)) -> SurfaceFit:
    """Eq. 38, f = a1·k_s² + a2·C_s² + a3·k_s·C_s + b, by least squares (eqs. 39-47).

    The columns are scaled by the nominal (k0, c0) before ``lstsq`` for conditioning; the
    coefficients are returned in SI units.
    """
    u, v, y = np.asarray(k_s) / k0, np.asarray(C_s) / c0, np.asarray(y, dtype=float)
    x = np.column_stack([u * u, v * v, u * v, np.ones_like(u)])
    beta, *_ = np.linalg.lstsq(x, y, rcond=None)
    a1, a2, a3, b = beta
    hess = np.array([[2 * a1, a3], [a3, 2 * a2]])
    eig = np.linalg.eigvalsh(hess)
    verdict = _verdict(eig, float(np.max(np.abs(eig))))
    # The gradient (2a1 u + a3 v, 2a2 v + a3 u) vanishes at the origin only (eqs. 40-41),
    # unless the form is singular (then along a line through the origin).
    stationary = None if verdict == "degenerate" else (0.0, 0.0)
    inside = stationary is not None and box[0] <= 0.0 <= box[1]

    def predict(uu, vv):
        return a1 * uu * uu + a2 * vv * vv + a3 * uu * vv + b

    bu, bv, bval, edge = _best_in_box(predict, box)
    return SurfaceFit(
        model="paper (eq. 38)", terms=("k_s²", "C_s²", "k_s·C_s", "1"),
        coefficients=(float(a1 / k0**2), float(a2 / c0**2), float(a3 / (k0 * c0)), float(b)),
        r_squared=_r2(y, x @ beta), stationary_point=stationary,
        hessian_eigenvalues=(float(eig[0]), float(eig[1])), verdict=verdict,
        inside_box=inside, best_in_box=(bu * k0, bv * c0, bval), best_on_boundary=edge)


def fit_full_quadratic(k_s: np.ndarray, C_s: np.ndarray, y: np.ndarray, k0: float, c0: float,
                       box: tuple[float, float] = (0.8, 1.2)) -> SurfaceFit:
    """b0 + b1·k_s + b2·C_s + b11·k_s² + b22·C_s² + b12·k_s·C_s by least squares."""
    u, v, y = np.asarray(k_s) / k0, np.asarray(C_s) / c0, np.asarray(y, dtype=float)
    x = np.column_stack([np.ones_like(u), u, v, u * u, v * v, u * v])
    beta, *_ = np.linalg.lstsq(x, y, rcond=None)
    b0, b1, b2, b11, b22, b12 = beta
    hess = np.array([[2 * b11, b12], [b12, 2 * b22]])
    eig = np.linalg.eigvalsh(hess)
    verdict = _verdict(eig, float(np.max(np.abs(eig))) + abs(b1) + abs(b2))
    stationary = None
    inside = False
    if verdict != "degenerate":
        su, sv = np.linalg.solve(hess, -np.array([b1, b2]))
        stationary = (float(su * k0), float(sv * c0))
        inside = bool(box[0] <= su <= box[1] and box[0] <= sv <= box[1])

    def predict(uu, vv):
        return b0 + b1 * uu + b2 * vv + b11 * uu * uu + b22 * vv * vv + b12 * uu * vv

    bu, bv, bval, edge = _best_in_box(predict, box)
    return SurfaceFit(
        model="full quadratic", terms=("1", "k_s", "C_s", "k_s²", "C_s²", "k_s·C_s"),
        coefficients=(float(b0), float(b1 / k0), float(b2 / c0), float(b11 / k0**2),
                      float(b22 / c0**2), float(b12 / (k0 * c0))),
        r_squared=_r2(y, x @ beta), stationary_point=stationary,
        hessian_eigenvalues=(float(eig[0]), float(eig[1])), verdict=verdict,
        inside_box=inside, best_in_box=(bu * k0, bv * c0, bval), best_on_boundary=edge)


@dataclass(frozen=True)
class ResponseSurface:
    """25 runs and both fits for one metric."""

    metric: str
    unit: str
    k_s: np.ndarray = field(repr=False)
    C_s: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)
    paper: SurfaceFit
    full: SurfaceFit
    best_run: tuple[float, float, float]
