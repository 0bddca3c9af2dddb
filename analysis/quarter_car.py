"""The quarter-car model of the paper (eqs. 4-12, 35): state space, transfer functions, responses.

State x = [x_s, ẋ_s, x_u, ẋ_u] (paper eqs. 7-10), input z(t) = road displacement (eq. 12).
Outputs, in the order of :data:`OUTPUTS`:

``body_displacement`` x_s, m; ``wheel_displacement`` x_u, m; ``body_acceleration`` ẍ_s, m/s²;
``wheel_acceleration`` ẍ_u, m/s²; ``suspension_travel`` x_s − x_u, m (rattle space, positive
when the suspension extends); ``dynamic_tyre_load`` k_t·(z − x_u), N (positive in compression;
road holding is lost when it reaches −(m_s + m_u)·g0).

Time response (:func:`simulate`) uses the exact discretisation for a road that is linear between
samples (first-order hold) and runs the recursion per mode of the discrete system matrix with
``scipy.signal.lfilter``, so 20 minutes at 250 Hz take a few milliseconds. The frequency-domain
fast path is :func:`analysis.ride_spectrum.spectral_rms`.

Transfer functions (paper eq. 35): with
Δ(s) = (m_s s² + C_s s + k_s)(m_u s² + C_s s + k_s + k_t) − (C_s s + k_s)²,
X_s/Z = k_t (C_s s + k_s)/Δ and X_u/Z = k_t (m_s s² + C_s s + k_s)/Δ. The paper prints
G(s) = k_t/Δ (no factor C_s s + k_s): its DC gain is 1/k_s m/m instead of 1, so it is not the
displacement transmissibility; :func:`printed_g` keeps it for the side-by-side report.

Examples
--------
>>> from analysis.parameters import quarter_car_preset
>>> p = quarter_car_preset("normal")
>>> [round(f, 4) for f in undamped_natural_frequencies(p)]
[0.1777, 1.6124]
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg, signal

from analysis.errors import AnalysisInputError
from analysis.parameters import QuarterCarParameters

__all__ = [
    "G0",
    "OUTPUTS",
    "QuarterCarModes",
    "QuarterCarResponse",
    "state_space",
    "mass_stiffness",
    "characteristic_coefficients",
    "undamped_natural_frequencies",
    "modes",
    "transfer_functions",
    "g_transfer_function",
    "printed_g",
    "frequency_response",
    "simulate",
    "simulate_on_wheel",
]

#: Standard gravity, m/s².
G0 = 9.80665
#: Output rows of :func:`state_space` and fields of :class:`QuarterCarResponse`.
OUTPUTS = ("body_displacement", "wheel_displacement", "body_acceleration",
           "wheel_acceleration", "suspension_travel", "dynamic_tyre_load")


def state_space(p: QuarterCarParameters) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A, B (paper eq. 12) and C, D for the six :data:`OUTPUTS`.

    Returns
    -------
    A : (4, 4), B : (4, 1), C : (6, 4), D : (6, 1) ndarrays
    """
    ms, mu, ks, kt, cs = p.m_s, p.m_u, p.k_s, p.k_t, p.C_s
    a = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-ks / ms, -cs / ms, ks / ms, cs / ms],
        [0.0, 0.0, 0.0, 1.0],
        [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu],
    ])
    b = np.array([[0.0], [0.0], [0.0], [kt / mu]])
    c = np.array([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        a[1],
        a[3],
        [1.0, 0.0, -1.0, 0.0],
        [0.0, 0.0, -kt, 0.0],
    ])
    d = np.array([[0.0], [0.0], [0.0], [kt / mu], [0.0], [kt]])
    return a, b, c, d


def mass_stiffness(p: QuarterCarParameters) -> tuple[np.ndarray, np.ndarray]:
    """M and K of the undamped quarter car, coordinates [x_s, x_u] (paper eq. 36)."""
    m = np.diag([p.m_s, p.m_u])
    k = np.array([[p.k_s, -p.k_s], [-p.k_s, p.k_s + p.k_t]])
    return m, k


def characteristic_coefficients(p: QuarterCarParameters) -> tuple[float, float, float]:
    """(a, b, c) of det(K − λM) = aλ² + bλ + c, λ = ω² (paper eq. 36)."""
    return (p.m_s * p.m_u, -(p.k_s * p.m_u + (p.k_s + p.k_t) * p.m_s), p.k_s * p.k_t)


def undamped_natural_frequencies(p: QuarterCarParameters) -> tuple[float, float]:
    """Body and wheel undamped natural frequencies, Hz, from det(K − ω²M) = 0 (eq. 36).

    The roots use the correct quadratic formula λ = (−b ± √(b² − 4ac)) / 2a.
    """
    a, b, c = characteristic_coefficients(p)
    root = math.sqrt(b * b - 4.0 * a * c)
    lam = sorted(((-b - root) / (2 * a), (-b + root) / (2 * a)))
    return tuple(math.sqrt(x) / (2 * math.pi) for x in lam)  # type: ignore[return-value]


@dataclass(frozen=True)
class QuarterCarModes:
    """Natural frequencies and damping of a quarter car.

    Attributes
    ----------
    undamped_hz : tuple of float
        (body, wheel) from det(K − ω²M) = 0.
    poles : tuple of complex
        Eigenvalues of A (eq. 12), sorted by magnitude.
    pole_natural_hz, pole_damping_ratio, pole_damped_hz : tuple of float
        For each pole with Im ≥ 0 (one per oscillating mode, real poles listed singly):
        |p|/2π, −Re p/|p| (NaN for a pole at the origin) and |Im p|/2π.
    xi_s, xi_u : float
        The paper's damping ratios (Table II): C_s/(2√(k_s m_s)), C_s/(2√(k_t m_u)).
    """

    undamped_hz: tuple[float, float]
    poles: tuple[complex, ...]
    pole_natural_hz: tuple[float, ...]
    pole_damping_ratio: tuple[float, ...]
    pole_damped_hz: tuple[float, ...]
    xi_s: float
    xi_u: float


def modes(p: QuarterCarParameters) -> QuarterCarModes:
    """Undamped natural frequencies, damped poles and damping ratios of ``p``."""
    a, *_ = state_space(p)
    poles = sorted(np.linalg.eigvals(a), key=lambda z: (abs(z), z.imag))
    upper = [z for z in poles if z.imag >= -1e-12]
    wn = [abs(z) for z in upper]
    return QuarterCarModes(
        undamped_hz=undamped_natural_frequencies(p),
        poles=tuple(complex(z) for z in poles),
        pole_natural_hz=tuple(float(w) / (2 * math.pi) for w in wn),
        # A pole at the origin (k_s or k_t = 0: a rigid-body mode, e.g. a fit that ran into
        # k_s -> 0) has no damping ratio: NaN, said by the caller's check of undamped_hz.
        pole_damping_ratio=tuple(float(-z.real / abs(z)) if abs(z) > 0 else math.nan
                                 for z in upper),
        pole_damped_hz=tuple(float(abs(z.imag)) / (2 * math.pi) for z in upper),
        xi_s=p.xi_s,
        xi_u=p.xi_u,
    )


def _polys(p: QuarterCarParameters) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    ms, mu, ks, kt, cs = p.m_s, p.m_u, p.k_s, p.k_t, p.C_s
    body = np.array([ms, cs, ks])
    wheel = np.array([mu, cs, ks + kt])
    couple = np.array([cs, ks])
    delta = np.polysub(np.polymul(body, wheel), np.polymul(couple, couple))
    xs = kt * couple
    xu = kt * body
    s2 = np.array([1.0, 0.0, 0.0])
    return {
        "body_displacement": (xs, delta),
        "wheel_displacement": (xu, delta),
        "body_acceleration": (np.polymul(s2, xs), delta),
        "wheel_acceleration": (np.polymul(s2, xu), delta),
        "suspension_travel": (np.polysub(xs, xu), delta),
        # k_t (Z − X_u) = k_t (Δ − X_u num)/Δ
        "dynamic_tyre_load": (kt * np.polysub(delta, xu), delta),
    }


def transfer_functions(p: QuarterCarParameters) -> dict:
    """python-control transfer functions from road displacement Z(s) to each output.

    Returns
    -------
    dict of str -> control.TransferFunction
        Keys are :data:`OUTPUTS`.
    """
    import control

    return {name: control.tf(np.trim_zeros(num, "f") if np.any(num) else [0.0], den)
            for name, (num, den) in _polys(p).items()}


def g_transfer_function(p: QuarterCarParameters):
    """G(s) = X_s(s)/R(s) = k_t (C_s s + k_s) / Δ(s): eq. 35 with its missing numerator factor."""
    return transfer_functions(p)["body_displacement"]


def printed_g(p: QuarterCarParameters):
    """G(s) exactly as eq. 35 is printed, k_t / Δ(s) (DC gain 1/k_s, not 1)."""
    import control

    _, delta = _polys(p)["body_displacement"]
    return control.tf([p.k_t], delta)


def _responses(ms, mu, ks, kt, cs, s):
    """Broadcasting closed-form responses to Z (all arguments may be arrays)."""
    body = ms * s * s + cs * s + ks
    couple = cs * s + ks
    delta = body * (mu * s * s + couple + kt) - couple * couple
    xs = kt * couple / delta
    xu = kt * body / delta
    return xs, xu


def frequency_response(p: QuarterCarParameters, f: np.ndarray,
                       output: str = "body_acceleration") -> np.ndarray:
    """Complex frequency response from road displacement to ``output`` at ``f`` Hz.

    Parameters
    ----------
    p : QuarterCarParameters
    f : array_like
        Frequencies, Hz.
    output : str
        One of :data:`OUTPUTS`.
    """
    if output not in OUTPUTS:
        raise AnalysisInputError(f"unknown output {output!r}; use one of {', '.join(OUTPUTS)}")
    s = 2j * np.pi * np.asarray(f, dtype=float)
    xs, xu = _responses(p.m_s, p.m_u, p.k_s, p.k_t, p.C_s, s)
    return {
        "body_displacement": lambda: xs,
        "wheel_displacement": lambda: xu,
        "body_acceleration": lambda: s * s * xs,
        "wheel_acceleration": lambda: s * s * xu,
        "suspension_travel": lambda: xs - xu,
        "dynamic_tyre_load": lambda: p.k_t * (1.0 - xu),
    }[output]()


# ---------------------------------------------------------------------------------------------
# Time domain
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class QuarterCarResponse:
    """Time response of a quarter car (every array has the length of the input).

    Attributes
    ----------
    t : ndarray
        s.
    body_displacement, wheel_displacement : ndarray
        m.
    body_acceleration, wheel_acceleration : ndarray
        m/s² (dynamic; gravity not included).
    suspension_travel : ndarray
        x_s − x_u, m.
    dynamic_tyre_load : ndarray
        N, positive in compression.
    final_state : ndarray
        Physical state [x_s, ẋ_s, x_u, ẋ_u] at the last sample: pass it as ``initial_state`` of
        the next chunk to continue seamlessly.
    """

    t: np.ndarray
    body_displacement: np.ndarray
    wheel_displacement: np.ndarray
    body_acceleration: np.ndarray
    wheel_acceleration: np.ndarray
    suspension_travel: np.ndarray
    dynamic_tyre_load: np.ndarray
    final_state: np.ndarray


def _foh_matrices(a: np.ndarray, b: np.ndarray, dt: float):
    """Φ, Γ1, Γ2 of the exact first-order-hold discretisation.

    x[k+1] = Φ x[k] + Γ1 u[k] + Γ2 (u[k+1] − u[k]), from the exponential of the block matrix
    [[A·T, B·T, 0], [0, 0, I], [0, 0, 0]] (Franklin, Powell & Workman, Digital Control, 6.3).
    """
    n, m = a.shape[0], b.shape[1]
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n] = a * dt
    block[:n, n:n + m] = b * dt
    block[n:n + m, n + m:] = np.eye(m)
    e = linalg.expm(block)
    return e[:n, :n], e[:n, n:n + m], e[:n, n + m:]


@functools.lru_cache(maxsize=64)
def _discretised(a_key: tuple, b_key: tuple, n_state: int, fs: float):
    """FOH matrices and the eigen-decomposition of Φ, memoised (pure function of A, B, fs).

    Chunked callers (the virtual tuk-tuk feeds 25-sample chunks) would otherwise pay the
    matrix exponential on every chunk.
    """
    a = np.array(a_key).reshape(n_state, n_state)
    b = np.array(b_key).reshape(n_state, 1)
    phi, gam1, gam2 = _foh_matrices(a, b, 1.0 / fs)
    lam, vec = np.linalg.eig(phi)
    defective = bool(np.linalg.cond(vec) > 1e8)
    vinv = None if defective else np.linalg.inv(vec)
    out = (phi, (gam1 - gam2)[:, 0].copy(), gam2[:, 0].copy(), lam, vec, vinv)
    for arr in out:
        if arr is not None:
            arr.flags.writeable = False  # shared by every caller of the memo
    return out


def _simulate_ss(a, b, c, d, u: np.ndarray, fs: float, x0: np.ndarray | None):
    """Exact FOH response of a single-input state space; returns (y (p, n), x_last)."""
    u = np.asarray(u, dtype=float)
    n_state = a.shape[0]
    phi, drive_now, drive_next, lam, vec, vinv = _discretised(
        tuple(a.ravel().tolist()), tuple(b.ravel().tolist()), n_state, float(fs))
    x0 = np.zeros(n_state) if x0 is None else np.asarray(x0, dtype=float)
    u_next = np.empty_like(u)
    u_next[:-1] = u[1:]
    u_next[-1] = u[-1]
    if vinv is None:  # defective (repeated poles): plain recursion, slow but exact
        x = np.empty((u.size, n_state))
        x[0] = x0
        for k in range(u.size - 1):
            x[k + 1] = phi @ x[k] + drive_now * u[k] + drive_next * u_next[k]
        states = x.T
    else:
        g_now, g_next = vinv @ drive_now, vinv @ drive_next
        eta0 = vinv @ x0
        states = np.zeros((n_state, u.size))
        done = np.zeros(n_state, dtype=bool)
        for j in range(n_state):
            if done[j]:
                continue
            # η[k+1] = λ η[k] + g_now u[k] + g_next u[k+1]  (one first-order recursion per mode)
            drive = g_now[j] * u + g_next[j] * u_next
            eta, _ = signal.lfilter([0.0, 1.0], [1.0, -lam[j]], drive, zi=[eta0[j]])
            done[j] = True
            partner = None
            if abs(lam[j].imag) > 1e-14:
                # the conjugate mode carries the conjugate response: 2·Re of this one's share
                rest = [i for i in range(n_state) if not done[i]]
                if rest:
                    partner = min(rest, key=lambda i: abs(lam[i] - np.conj(lam[j])))
                    done[partner] = True
            share = np.outer(vec[:, j], eta).real
            states += 2.0 * share if partner is not None else share
    y = c @ states + d @ u[None, :]
    return y, states[:, -1].copy()


def simulate(p: QuarterCarParameters, road_z: np.ndarray, fs: float,
             initial_state: np.ndarray | None = None) -> QuarterCarResponse:
    """Time response of the quarter car to a road displacement series (paper eq. 12).

    Parameters
    ----------
    p : QuarterCarParameters
    road_z : array_like
        Road displacement under the tyre, m, sampled at ``fs`` (e.g. ``RoadProfile.z``).
    fs : float
        Sample rate, Hz.
    initial_state : array_like, optional
        [x_s, ẋ_s, x_u, ẋ_u] at the first sample (default: at rest). Use the previous
        chunk's ``final_state`` to simulate a long road in pieces.

    Returns
    -------
    QuarterCarResponse

    Examples
    --------
    >>> from analysis.parameters import quarter_car_preset
    >>> from analysis.road import iso8608_profile
    >>> road = iso8608_profile("C", 30, 60, 250, seed=2)
    >>> r = simulate(quarter_car_preset("field"), road.z, road.fs)
    >>> r.body_acceleration.shape
    (15000,)
    """
    road_z = np.asarray(road_z, dtype=float)
    if road_z.ndim != 1 or road_z.size < 2:
        raise AnalysisInputError("simulate: road_z must be a 1-D series of at least 2 samples")
    if not np.all(np.isfinite(road_z)):
        raise AnalysisInputError("simulate: road_z contains NaN or inf")
    if not (np.isfinite(fs) and fs > 0):
        raise AnalysisInputError(f"simulate: sample rate {fs!r} must be positive")
    a, b, c, d = state_space(p)
    y, x_last = _simulate_ss(a, b, c, d, road_z, fs, initial_state)
    t = np.arange(road_z.size) / fs
    return QuarterCarResponse(t, *y, final_state=x_last)


def simulate_on_wheel(p: QuarterCarParameters, wheel_acceleration: np.ndarray,
                      fs: float) -> QuarterCarResponse:
    """The sprung mass driven by a measured wheel (differential) acceleration.

    "What if on my road": the differential sensor gives ẍ_u; with y = x_s − x_u the sprung
    mass obeys m_s ÿ + C_s ẏ + k_s y = −m_s ẍ_u (eq. 4 in relative coordinates) and the body
    acceleration is −(k_s y + C_s ẏ)/m_s. The wheel motion is taken as measured, i.e. the
    candidate suspension is assumed not to change it (the unsprung mass is ten times lighter and
    tyre-dominated). The dynamic tyre load is estimated from Newton on the whole quarter car,
    m_s ẍ_s + m_u ẍ_u. Displacements are relative only: ``body_displacement`` is y and
    ``wheel_displacement`` is zero.

    Parameters
    ----------
    p : QuarterCarParameters
    wheel_acceleration : array_like
        Dynamic vertical acceleration of the differential, m/s² (gravity removed).
    fs : float
        Sample rate, Hz.
    """
    u = np.asarray(wheel_acceleration, dtype=float)
    if u.ndim != 1 or u.size < 2 or not np.all(np.isfinite(u)):
        raise AnalysisInputError("wheel acceleration must be a finite 1-D series (m/s²)")
    if not (np.isfinite(fs) and fs > 0):
        raise AnalysisInputError(f"sample rate {fs!r} must be positive")
    ms, ks, cs = p.m_s, p.k_s, p.C_s
    a = np.array([[0.0, 1.0], [-ks / ms, -cs / ms]])
    b = np.array([[0.0], [-1.0]])
    c = np.array([[1.0, 0.0], [-ks / ms, -cs / ms]])
    d = np.zeros((2, 1))
    y, x_last = _simulate_ss(a, b, c, d, u, fs, None)
    travel, body_acc = y
    t = np.arange(u.size) / fs
    zeros = np.zeros_like(u)
    return QuarterCarResponse(t, body_displacement=travel, wheel_displacement=zeros,
                              body_acceleration=body_acc, wheel_acceleration=u.copy(),
                              suspension_travel=travel,
                              dynamic_tyre_load=ms * body_acc + p.m_u * u,
                              final_state=np.array([x_last[0], x_last[1], 0.0, 0.0]))
