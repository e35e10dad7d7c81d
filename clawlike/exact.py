"""Exact solutions used by the validation problems and the tests.

Each function is vectorised over ``x`` and returns q with shape
``(num_eqn, x.size)``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

__all__ = ["dam_break", "dam_break_middle_state", "burgers_riemann", "mangeney"]


def dam_break_middle_state(h_left: float, h_right: float, g: float) -> tuple[float, float]:
    """Middle depth and velocity of the wet dam break (left rarefaction, right shock).

    Notes
    -----
    The middle state (h_m, u_m) joins the left state by a 1-rarefaction,
    u_m = 2(√(g h_l) − √(g h_m)), and the right state by a 2-shock,
    u_m = (h_m − h_r) √(g (1/h_m + 1/h_r) / 2) (LeVeque 2002 §13.9-13.10);
    h_m is the root in (h_r, h_l) of the difference of the two.
    """
    c_left = math.sqrt(g * h_left)

    def mismatch(h):
        rarefaction = 2.0 * (c_left - math.sqrt(g * h))
        shock = (h - h_right) * math.sqrt(0.5 * g * (1.0 / h + 1.0 / h_right))
        return rarefaction - shock

    h_mid = brentq(mismatch, h_right, h_left, xtol=1e-15, rtol=1e-15, maxiter=200)
    return h_mid, 2.0 * (c_left - math.sqrt(g * h_mid))


def dam_break(x: np.ndarray, t: float, h_left: float, h_right: float, g: float,
              x_dam: float = 0.0) -> np.ndarray:
    """Exact dam break: Stoker's solution for h_right > 0, Ritter's for h_right = 0.

    Parameters
    ----------
    x : ndarray, shape (n,)  [m]
    t : float  [s]
    h_left, h_right : float
        Initial depths [m] left and right of the dam, ``h_left > h_right >= 0``.
    g : float
        Gravity [m s-2].
    x_dam : float
        Dam position [m].

    Returns
    -------
    ndarray, shape (2, n): depth h [m] and momentum hu [m2 s-1].

    Examples
    --------
    >>> q = dam_break(np.array([-10.0, 10.0]), 1.0, 3.0, 1.0, 1.0)
    >>> q.tolist()
    [[3.0, 1.0], [0.0, 0.0]]
    """
    x = np.asarray(x, dtype=float)
    h = np.where(x < x_dam, h_left, h_right).astype(float)
    u = np.zeros_like(h)
    if t <= 0:
        return np.array([h, h * u])
    xi = (x - x_dam) / t
    c_left = math.sqrt(g * h_left)
    if h_right > 0:
        h_mid, u_mid = dam_break_middle_state(h_left, h_right, g)
        c_mid = math.sqrt(g * h_mid)
        shock_speed = h_mid * u_mid / (h_mid - h_right)
        fan_tail = u_mid - c_mid
    else:
        h_mid, u_mid, shock_speed, fan_tail = 0.0, 2.0 * c_left, 2.0 * c_left, 2.0 * c_left
    fan = (xi >= -c_left) & (xi < fan_tail)
    middle = (xi >= fan_tail) & (xi < shock_speed)
    h[fan] = (2.0 * c_left - xi[fan]) ** 2 / (9.0 * g)
    u[fan] = 2.0 * (xi[fan] + c_left) / 3.0
    h[middle] = h_mid
    u[middle] = u_mid
    return np.array([h, h * u])


def burgers_riemann(x: np.ndarray, t: float, q_left: float, q_right: float,
                    x0: float = 0.0) -> np.ndarray:
    """Entropy solution of Burgers' equation q_t + (q²/2)_x = 0 for a Riemann problem.

    >>> burgers_riemann(np.array([-1.0, 0.25, 1.0]), 0.5, -1.0, 1.0).tolist()
    [[-1.0, 0.5, 1.0]]
    """
    x = np.asarray(x, dtype=float)
    if t <= 0:
        return np.where(x < x0, q_left, q_right)[None].astype(float)
    xi = (x - x0) / t
    if q_left > q_right:  # shock
        q = np.where(xi < 0.5 * (q_left + q_right), q_left, q_right)
    else:  # rarefaction
        q = np.clip(xi, q_left, q_right)
    return q[None].astype(float)


def mangeney(x: np.ndarray, t: float, h0: float, theta_deg: float, delta_deg: float,
             g: float) -> np.ndarray:
    """Mangeney, Heinrich & Roche (2000) granular dam break on an incline.

    An infinite reservoir of depth h0 for x < 0, dry for x > 0, on a slope θ
    with Coulomb friction tan δ; valid while u > 0 everywhere. With
    m = g sinθ − g cosθ tanδ and c0 = √(g cosθ h0)::

        h = (2c0 − x/t + m t/2)² / (9 g cosθ),  u = (2/3)(c0 + x/t + m t)
            for −c0 t + m t²/2 ≤ x ≤ 2c0 t + m t²/2,
        h = h0, u = m t behind the rarefaction; dry ahead of the front.

    Returns ndarray, shape (2, n): h [m] and hu [m2 s-1].
    """
    x = np.asarray(x, dtype=float)
    theta, delta = math.radians(theta_deg), math.radians(delta_deg)
    m = g * math.sin(theta) - g * math.cos(theta) * math.tan(delta)
    c0 = math.sqrt(g * math.cos(theta) * h0)
    if t <= 0:
        h = np.where(x < 0, h0, 0.0)
        return np.array([h, np.zeros_like(h)])
    shift = 0.5 * m * t * t
    behind = x < -c0 * t + shift
    fan = ~behind & (x <= 2.0 * c0 * t + shift)
    h = np.zeros_like(x)
    u = np.zeros_like(x)
    h[behind], u[behind] = h0, m * t
    h[fan] = (2.0 * c0 - x[fan] / t + 0.5 * m * t) ** 2 / (9.0 * g * math.cos(theta))
    u[fan] = 2.0 / 3.0 * (c0 + x[fan] / t + m * t)
    return np.array([h, h * u])


def mangeney_front(t: float, h0: float, theta_deg: float, delta_deg: float, g: float) -> float:
    """Front position x_f = 2 c0 t + m t²/2 of :func:`mangeney` [m]."""
    theta, delta = math.radians(theta_deg), math.radians(delta_deg)
    m = g * math.sin(theta) - g * math.cos(theta) * math.tan(delta)
    return 2.0 * math.sqrt(g * math.cos(theta) * h0) * t + 0.5 * m * t * t
