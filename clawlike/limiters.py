"""Wave limiters φ(θ) for the high-resolution correction (LeVeque 2002 §6.9, §9.13).

θ is the ratio of the upwind wave's projection to the wave itself,
θ_p = (W_p,I · W_p,i) / (W_p,i · W_p,i), with I the upwind interface.

Examples
--------
>>> import numpy as np
>>> phi = limiter_function("mc")
>>> phi(np.array([-1.0, 0.5, 1.0, 3.0])).tolist()
[0.0, 0.75, 1.0, 2.0]
"""

from __future__ import annotations

import numpy as np

from clawlike.errors import ClawlikeInputError, suggest
from clawlike.jit import njit

__all__ = ["LIMITERS", "limiter_id", "limiter_function", "phi_scalar", "phi_of_projection",
           "phi_of_projections"]

#: Limiter names and the integer ids the compiled kernels use.
LIMITERS: dict[str, int] = {"none": 0, "minmod": 1, "superbee": 2, "vanleer": 3, "mc": 4}


def limiter_id(name: str) -> int:
    """Integer id of a limiter name; raises ClawlikeInputError for unknown names."""
    try:
        return LIMITERS[name]
    except (KeyError, TypeError):
        raise ClawlikeInputError(
            f"unknown limiter {name!r}{suggest(name, LIMITERS)}; known: {', '.join(LIMITERS)}"
        ) from None


@njit(cache=True, error_model="numpy")
def phi_scalar(theta: float, limiter: int) -> float:
    """φ(θ) for one value; ``limiter`` is an id from :data:`LIMITERS`."""
    if limiter == 0:  # unlimited Lax-Wendroff
        return 1.0
    if limiter == 1:  # minmod
        return max(0.0, min(1.0, theta))
    if limiter == 2:  # superbee
        return max(0.0, min(1.0, 2.0 * theta), min(2.0, theta))
    if limiter == 3:  # van Leer
        return (theta + abs(theta)) / (1.0 + abs(theta))
    # monotonized centred
    return max(0.0, min((1.0 + theta) / 2.0, 2.0, 2.0 * theta))


@njit(cache=True, error_model="numpy")
def phi_of_projection(dot: float, wnorm2: float, limiter: int) -> float:
    """φ(θ) with θ = dot / wnorm2 (upwind projection over wave norm²), 0 if wnorm2 = 0.

    The one limiter of every update path (compiled and NumPy). Van Leer is
    evaluated as (dot + |dot|)/(wnorm2 + |dot|), the same φ with one division.
    Every limiter's formula is evaluated (each as :func:`phi_scalar` does) and the
    chosen one selected, without branches, so that the loops calling it can run on
    vector registers (the update of :mod:`clawlike.wavestep`). One division serves
    all: its operands are van Leer's for van Leer, else those of θ, so the chosen
    limiter's value is the one :func:`phi_scalar` gives (the others, evaluated on
    the wrong ratio, are then not selected).
    """
    van_leer = limiter == 3
    # van Leer's φ itself for van Leer, else θ
    theta = ((dot + abs(dot)) if van_leer else dot) / ((wnorm2 + abs(dot)) if van_leer
                                                       else wnorm2)
    minmod = max(0.0, min(1.0, theta))
    superbee = max(0.0, min(1.0, 2.0 * theta), min(2.0, theta))
    mc = max(0.0, min((1.0 + theta) / 2.0, 2.0, 2.0 * theta))
    phi = theta if van_leer else mc
    phi = superbee if limiter == 2 else phi
    phi = minmod if limiter == 1 else phi
    phi = 1.0 if limiter == 0 else phi
    return 0.0 if wnorm2 == 0.0 else phi


@njit(cache=True, error_model="numpy")
def phi_of_projections(dot: np.ndarray, wnorm2: np.ndarray, limiter: int) -> np.ndarray:
    """:func:`phi_of_projection` elementwise over arrays of one shape."""
    out = np.empty(dot.shape)
    flat_out = out.reshape(out.size)
    flat_dot = np.ascontiguousarray(dot).reshape(dot.size)
    flat_norm = np.ascontiguousarray(wnorm2).reshape(wnorm2.size)
    for j in range(flat_out.size):
        flat_out[j] = phi_of_projection(flat_dot[j], flat_norm[j], limiter)
    return out


def limiter_function(name: str):
    """φ(θ) of the named limiter on an array (by the compiled :func:`phi_scalar`)."""
    lid = limiter_id(name)
    return lambda theta: phi_of_projections(np.asarray(theta, dtype=np.float64),
                                            np.ones(np.shape(theta)), lid)
