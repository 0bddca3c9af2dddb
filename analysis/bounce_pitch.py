"""The bounce-pitch 2-DOF body model of the paper (Table I, eqs. 13-34 and 49-78).

Coordinates X = [x, θ]: vertical displacement of the centre of mass (m) and pitch angle (rad).
A point at distance s from the centre of mass, positive toward spring 2, moves x + s·θ
(eqs. 55-56: spring 1 at −d1 stretches by x − d1·θ, spring 2 at +d2 by x + d2·θ). Then

    M = diag(M, J0),   K = [[k1 + k2, −k1·d1 + k2·d2], [−k1·d1 + k2·d2, k1·d1² + k2·d2²]]  (eq. 57)

and det(K − ω²M) = a·λ² + b·λ + c with λ = ω², a = M·J0, b = −(M·K22 + J0·K11), c = det K,
solved with λ = (−b ± √(b² − 4ac)) / 2a (the paper prints eq. 15 as "−b ± √(b²+4ac)/2a").

Modes are ordered by ascending frequency here; the paper calls the *higher* one "mode 1".
Amplitude ratios r = Θ/X (eqs. 16-17), mass-normalised shapes XᵀMX = 1 (eqs. 58-66), modal
matrix [X] (eq. 29), modal coordinates q(0) = [X]ᵀ M X(0) (eq. 30), and the free response
X(t) = [X] q(t) with q_i(t) = q_i(0) cos ω_i t + (q̇_i(0)/ω_i) sin ω_i t (eq. 31; the paper
prints q_i(0)/ω_i where the initial *velocity* belongs).

Examples
--------
>>> from analysis.parameters import bounce_pitch_preset
>>> m = modal_analysis(bounce_pitch_preset("table1"))
>>> [round(w, 5) for w in m.omega]
[1.66385, 1.71824]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from analysis.errors import AnalysisInputError
from analysis.parameters import BouncePitchParameters

__all__ = [
    "BouncePitchModes",
    "FreeResponse",
    "mass_matrix",
    "stiffness_matrix",
    "characteristic_coefficients",
    "natural_frequencies",
    "amplitude_ratio",
    "modal_analysis",
    "modal_coordinates",
    "free_response",
]


def mass_matrix(p: BouncePitchParameters) -> np.ndarray:
    """M = diag(M, J0) (eq. 57)."""
    return np.diag([p.M, p.J0])


def stiffness_matrix(p: BouncePitchParameters) -> np.ndarray:
    """K of eq. 57 (eq. 49 prints the off-diagonal as −(k1 + k2)·d1: a sign error)."""
    k12 = -p.k1 * p.d1 + p.k2 * p.d2
    return np.array([[p.k1 + p.k2, k12], [k12, p.k1 * p.d1**2 + p.k2 * p.d2**2]])


def characteristic_coefficients(p: BouncePitchParameters) -> tuple[float, float, float]:
    """(a, b, c) of det(K − λM) = aλ² + bλ + c, λ = ω² (eqs. 14, 50-51)."""
    k = stiffness_matrix(p)
    return (float(p.M * p.J0), float(-(p.M * k[1, 1] + p.J0 * k[0, 0])), float(np.linalg.det(k)))


def natural_frequencies(p: BouncePitchParameters) -> tuple[float, float]:
    """ω1 < ω2, rad/s, from the correct quadratic formula (eq. 15 done right)."""
    a, b, c = characteristic_coefficients(p)
    disc = b * b - 4.0 * a * c
    if disc < 0:  # cannot happen for symmetric positive K, M; guard against bad input anyway
        raise AnalysisInputError("bounce-pitch: complex natural frequencies; check K and M")
    root = math.sqrt(disc)
    lam = sorted(((-b - root) / (2 * a), (-b + root) / (2 * a)))
    if lam[0] <= 0:
        raise AnalysisInputError("bounce-pitch: the stiffness matrix is not positive definite")
    return math.sqrt(lam[0]), math.sqrt(lam[1])


def amplitude_ratio(p: BouncePitchParameters, omega: float, row: int = 0) -> float:
    """r = Θ/X at ``omega`` from row ``row`` of (K − ω²M)·[X, Θ] = 0 (eqs. 16-17, 52).

    Both rows give the same r at a natural frequency; the paper computes both (its "(1)" and
    "(2)" lines).
    """
    d = stiffness_matrix(p) - omega**2 * mass_matrix(p)
    num, den = (-d[0, 0], d[0, 1]) if row == 0 else (-d[1, 0], d[1, 1])
    return float(num / den) if den != 0 else math.inf


@dataclass(frozen=True)
class BouncePitchModes:
    """Modal analysis of the bounce-pitch model (ascending frequency).

    Attributes
    ----------
    K, M : ndarray (2, 2)
        Stiffness and mass matrices.
    coefficients : tuple of float
        (a, b, c) of the characteristic polynomial in λ = ω².
    omega : tuple of float
        Natural frequencies, rad/s.
    frequency_hz : tuple of float
        The same in Hz.
    ratios : tuple of float
        r = Θ/X of each mode, rad/m.
    normalisers : tuple of float
        √([1 r] M [1 r]ᵀ): the mass-normalised shape is [1, r] / normaliser (paper "1/33.186");
        ∞ for a pure pitch mode.
    modal_matrix : ndarray (2, 2)
        Columns are the mass-normalised shapes ([X]ᵀ M [X] = I).
    nodes_m : tuple of float
        Each mode's node (pitch centre): the point s = −1/r from the centre of mass, positive
        toward spring 2, that does not move vertically.
    node_inside_wheelbase : tuple of bool
        Whether −d1 ≤ s ≤ d2 (a pitch-dominant mode has its node between the springs).
    """

    K: np.ndarray
    M: np.ndarray
    coefficients: tuple[float, float, float]
    omega: tuple[float, float]
    frequency_hz: tuple[float, float]
    ratios: tuple[float, float]
    normalisers: tuple[float, float]
    modal_matrix: np.ndarray
    nodes_m: tuple[float, float]
    node_inside_wheelbase: tuple[bool, bool]


def modal_analysis(p: BouncePitchParameters) -> BouncePitchModes:
    """Natural frequencies, amplitude ratios, mass-normalised modes and nodes of ``p``.

    The frequencies come from the characteristic polynomial (the paper's route); the shapes
    from the generalised symmetric eigenproblem K v = ω² M v (``scipy.linalg.eigh``), which
    also copes with a decoupled body (k1·d1 = k2·d2: pure bounce and pure pitch, r = 0 or ∞).
    """
    k, m = stiffness_matrix(p), mass_matrix(p)
    omega = natural_frequencies(p)
    _, vecs = linalg.eigh(k, m)  # ascending, Vᵀ M V = I
    modal = np.empty((2, 2))
    for i in range(2):
        v = vecs[:, i]
        lead = 0 if abs(v[0]) > 1e-12 * abs(v[1]) else 1  # pure pitch: fix θ's sign instead
        modal[:, i] = v if v[lead] > 0 else -v
    with np.errstate(divide="ignore"):
        ratios = tuple(float(modal[1, i] / modal[0, i]) if modal[0, i] != 0 else math.inf
                       for i in range(2))
        nodes = tuple(float(-modal[0, i] / modal[1, i]) if modal[1, i] != 0 else math.inf
                      for i in range(2))
    norms = tuple(1.0 / modal[0, i] if modal[0, i] != 0 else math.inf for i in range(2))
    return BouncePitchModes(
        K=k, M=m, coefficients=characteristic_coefficients(p), omega=omega,
        frequency_hz=tuple(w / (2 * math.pi) for w in omega),  # type: ignore[arg-type]
        ratios=ratios,  # type: ignore[arg-type]
        normalisers=norms,  # type: ignore[arg-type]
        modal_matrix=modal,
        nodes_m=nodes,  # type: ignore[arg-type]
        node_inside_wheelbase=tuple(bool(-p.d1 <= s <= p.d2) for s in nodes),  # type: ignore
    )


def modal_coordinates(modes: BouncePitchModes, x0: np.ndarray,
                      v0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """q(0) = [X]ᵀ M X(0) and q̇(0) = [X]ᵀ M Ẋ(0) (eq. 30).

    Parameters
    ----------
    modes : BouncePitchModes
    x0 : array_like (2,)
        [x(0) m, θ(0) rad].
    v0 : array_like (2,), optional
        [ẋ(0), θ̇(0)], default zero.
    """
    x0 = np.asarray(x0, dtype=float).reshape(2)
    v0 = np.zeros(2) if v0 is None else np.asarray(v0, dtype=float).reshape(2)
    proj = modes.modal_matrix.T @ modes.M
    return proj @ x0, proj @ v0


@dataclass(frozen=True)
class FreeResponse:
    """X(t) = Σ_i (cos_coefficients[:, i]·cos ω_i t + sin_coefficients[:, i]·sin ω_i t).

    Attributes
    ----------
    omega : tuple of float
        rad/s (ascending).
    q0, qdot0 : ndarray (2,)
        Modal coordinates and velocities at t = 0.
    cos_coefficients, sin_coefficients : ndarray (2, 2)
        Row 0 is x (m), row 1 is θ (rad); column i is mode i.
    """

    omega: tuple[float, float]
    q0: np.ndarray
    qdot0: np.ndarray
    cos_coefficients: np.ndarray
    sin_coefficients: np.ndarray

    def evaluate(self, t: np.ndarray) -> np.ndarray:
        """[x(t), θ(t)] at the times ``t`` (s); shape (2, len(t))."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = np.asarray(self.omega)[:, None]
        return self.cos_coefficients @ np.cos(w * t) + self.sin_coefficients @ np.sin(w * t)


def free_response(p: BouncePitchParameters, x0: np.ndarray,
                  v0: np.ndarray | None = None) -> FreeResponse:
    """Free (undamped) response from initial conditions by modal superposition (eqs. 30-34).

    Examples
    --------
    >>> from analysis.parameters import bounce_pitch_preset
    >>> r = free_response(bounce_pitch_preset(), [0.0, 0.2617])
    >>> [round(float(v), 5) for v in r.cos_coefficients[0]]
    [-0.07721, 0.07721]
    """
    modes = modal_analysis(p)
    q0, qd0 = modal_coordinates(modes, x0, v0)
    w = np.asarray(modes.omega)
    return FreeResponse(omega=modes.omega, q0=q0, qdot0=qd0,
                        cos_coefficients=modes.modal_matrix * q0[None, :],
                        sin_coefficients=modes.modal_matrix * (qd0 / w)[None, :])
