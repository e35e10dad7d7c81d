"""Source terms, the generic ODE integrators and fractional-step splitting.

A source term advances ``q_t = ψ(q, aux, x, t)`` (and possibly ``aux``) over
``[t, t + Δt]`` in place. It declares what it changes and offers an exact
update (:meth:`SourceTerm.step_exact`), a right-hand side for the generic
integrators (:meth:`SourceTerm.rhs`), or both.

Splitting (LeVeque 2002 §17.3-17.5), with H the hyperbolic step and S the
sources in their given order::

    godunov:  S(Δt) ∘ H(Δt)
    strang:   S(Δt/2) ∘ H(Δt) ∘ S(Δt/2)    (the second half in reverse order)
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from clawlike.errors import ClawlikeInputError, NonFiniteStateError, suggest

__all__ = ["SourceContext", "SourceTerm", "INTEGRATORS", "SPLITTINGS", "advance_source",
           "tr_bdf2_step", "chosen_integrator"]

INTEGRATORS = ("exact", "euler", "rk2", "trbdf2")
SPLITTINGS = ("godunov", "strang")
TRBDF2_GAMMA = 2.0 - np.sqrt(2.0)


@dataclass
class SourceContext:
    """What a source step sees.

    Attributes
    ----------
    q : ndarray, shape (num_eqn, num_cells)
        Interior state of the whole grid (a view; modify in place).
    aux : ndarray, shape (num_aux, num_cells)
        Interior auxiliary fields (a view; modify in place).
    x : ndarray, shape (num_cells,)
        Cell centres [m].
    dx : float
        Cell width [m].
    active : slice
        The cells where material is (plus a margin); cells outside it are
        guaranteed untouched by the flow and need no work.
    memory : dict
        This source's persistent event state (JSON-serialisable scalars),
        saved with every frame so that a resumed run continues exactly.
    budget : dict
        Mass accounting shared by all sources: sources add to
        ``budget["added"]`` what they bring into the domain (m² per unit width).
    compiled : bool
        True for the compiled (Numba) path, False for the plain-NumPy reference
        path (``--set kernel=numpy``); a source with both implementations uses
        the one asked for, and they must agree to round-off.
    """

    q: np.ndarray
    aux: np.ndarray
    x: np.ndarray
    dx: float
    active: slice
    memory: dict = field(default_factory=dict)
    budget: dict = field(default_factory=dict)
    compiled: bool = True


@dataclass(frozen=True)
class SourceTerm:
    """Base class of source terms (frozen dataclass: fields are its parameters).

    Mandatory: ``changes`` (names of the q components and ``"aux:NAME"``
    fields it modifies) and at least one of :meth:`step_exact` and
    :meth:`rhs`. Optional: :meth:`initial_memory` (event state),
    :meth:`preferred_integrator` and :meth:`is_idle` (True when the term
    cannot act at time t, so the step skips it at no cost).
    """

    name: ClassVar[str] = "unnamed"
    changes: ClassVar[tuple[str, ...]] = ()
    has_exact: ClassVar[bool] = False
    has_rhs: ClassVar[bool] = False
    #: Integrators the term implements itself (per cell, compiled), used instead of
    #: the generic ones below; such a term defines ``step_integrator``.
    own_integrators: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs) -> None:
        """A term that declares an exact update or a right-hand side must define it:
        ``step_exact(ctx, t, dt)`` (in place, over [t, t + dt]) for ``has_exact``, and
        ``rhs(q, aux, x, t) -> ψ`` (shaped like q; x the cell centres [m] of the same
        cells) for ``has_rhs``."""
        super().__init_subclass__(**kwargs)
        for flag, method in (("has_exact", "step_exact"), ("has_rhs", "rhs")):
            if getattr(cls, flag) and not callable(getattr(cls, method, None)):
                raise TypeError(f"{cls.__name__} sets {flag} but defines no {method}()")
        if cls.has_rhs:
            _check_arguments(cls, "rhs", ("q", "aux", "x", "t"))
        if cls.own_integrators and not callable(getattr(cls, "step_integrator", None)):
            raise TypeError(f"{cls.__name__} sets own_integrators but defines no "
                            "step_integrator()")

    def initial_memory(self) -> dict:
        """Event state at t = 0."""
        return {}

    def preferred_integrator(self) -> str:
        """Integrator used when ``exact`` is asked for but none is offered."""
        return "exact" if self.has_exact else "rk2"

    def is_idle(self, t: float, memory: dict) -> bool:
        """True when the term does nothing from time t on (then it is skipped)."""
        return False


def _check_arguments(cls: type, method: str, names: tuple[str, ...]) -> None:
    """TypeError unless ``cls.method`` takes exactly the positional arguments ``names``."""
    parameters = list(inspect.signature(getattr(cls, method)).parameters)[1:]  # after self
    if tuple(parameters) != names and len(parameters) != len(names):
        raise TypeError(f"{cls.__name__}.{method} must take ({', '.join(names)}), "
                        f"not ({', '.join(parameters)})")


def _euler(src, q, aux, x, t, dt):
    q += dt * src.rhs(q, aux, x, t)


def _rk2(src, q, aux, x, t, dt):
    k1 = src.rhs(q, aux, x, t)
    k2 = src.rhs(q + dt * k1, aux, x, t + dt)
    q += 0.5 * dt * (k1 + k2)


def _newton_block(src, aux, x, t, rhs_const, coef, q_guess, iterations=20, tol=1e-13):
    """Solve ``q - coef ψ(q) = rhs_const`` cell by cell (block-diagonal Jacobian).

    The Jacobian of a local source is block diagonal; its blocks are found by
    one finite-difference evaluation per component. Unconverged after
    ``iterations`` steps, it raises :class:`NonFiniteStateError` rather than
    return a wrong stage (plain Newton can cycle on a steep right-hand side).
    """
    q = q_guess.copy()
    num_eqn = q.shape[0]
    for iteration in range(iterations + 1):
        f = src.rhs(q, aux, x, t)
        residual = q - coef * f - rhs_const
        scale = np.maximum(np.abs(q), 1e-12)
        if np.all(np.abs(residual) <= tol * scale):
            break
        if iteration == iterations:  # a silent unconverged stage would be a wrong result
            worst = int(np.argmax(np.max(np.abs(residual) / scale, axis=0)))
            raise NonFiniteStateError(
                f"TR-BDF2: Newton's iteration for source {src.name!r} did not converge in "
                f"{iterations} iterations at t={t:.9g} s (relative residual "
                f"{np.max(np.abs(residual[:, worst]) / scale[:, worst]):.3g} in window cell "
                f"{worst}); try a smaller dt_max or the integrator 'rk2'")
        jac = np.empty((q.shape[1], num_eqn, num_eqn))
        for k in range(num_eqn):
            h = 1e-7 * np.maximum(np.abs(q[k]), 1e-8)
            qp = q.copy()
            qp[k] += h
            jac[:, :, k] = ((src.rhs(qp, aux, x, t) - f) / h).T
        matrix = np.eye(num_eqn)[None] - coef * jac
        q = q - np.linalg.solve(matrix, residual.T[:, :, None])[:, :, 0].T
    return q


def tr_bdf2_step(src: SourceTerm, q: np.ndarray, aux: np.ndarray, x: np.ndarray, t: float,
                 dt: float) -> None:
    """One TR-BDF2 step of ``q_t = src.rhs(q, aux, x, t)`` in place (LeVeque 2007 §8.5).

    ``q`` (num_eqn, n), ``aux`` (num_aux, n) and ``x`` (n,) [m] are the same n cells.

    Notes
    -----
    With γ = 2 − √2, a trapezoidal stage to t + γΔt then a BDF2 stage::

        Q* = Qⁿ + (γΔt/2) (ψ(Qⁿ) + ψ(Q*))
        Qⁿ⁺¹ − ((1−γ)/(2−γ)) Δt ψ(Qⁿ⁺¹) = Q*/(γ(2−γ)) − ((1−γ)²/(γ(2−γ))) Qⁿ

    L-stable and second order; each implicit stage is solved by Newton's
    method with a finite-difference block-diagonal Jacobian.
    """
    g = TRBDF2_GAMMA
    q0 = q.copy()
    stage_rhs = q0 + 0.5 * g * dt * src.rhs(q0, aux, x, t)
    q_star = _newton_block(src, aux, x, t + g * dt, stage_rhs, 0.5 * g * dt, q0)
    bdf_rhs = q_star / (g * (2.0 - g)) - (1.0 - g) ** 2 / (g * (2.0 - g)) * q0
    q[...] = _newton_block(src, aux, x, t + dt, bdf_rhs, (1.0 - g) / (2.0 - g) * dt, q_star)


_GENERIC = {"euler": _euler, "rk2": _rk2, "trbdf2": tr_bdf2_step}


def check_integrator(name: str) -> str:
    if name not in INTEGRATORS:
        raise ClawlikeInputError(
            f"unknown integrator {name!r}{suggest(name, INTEGRATORS)}; "
            f"known: {', '.join(INTEGRATORS)}"
        )
    return name


def chosen_integrator(src: SourceTerm, integrator: str) -> str:
    """The step :func:`advance_source` takes for ``src`` under the run's ``integrator``.

    ``"exact"`` (the term's exact update), one of the term's ``own_integrators`` or a
    generic integrator's name. ``exact`` asked for, or a term without a right-hand side,
    gives the exact update, or the preferred integrator of a term that has none.
    """
    if integrator == "exact" or not src.has_rhs:
        return "exact" if src.has_exact else src.preferred_integrator()
    return integrator


def advance_source(src: SourceTerm, ctx: SourceContext, t: float, dt: float,
                   integrator: str) -> None:
    """Advance one source over [t, t + dt] with the chosen integrator.

    ``exact`` uses the term's exact update, or its preferred integrator if it
    has none. A generic integrator is used for terms that offer a
    right-hand side, unless the term implements that integrator itself
    (``own_integrators``: per-cell compiled kernels with analytic Jacobians);
    terms that only have an exact update (mass transfer, events) always use it.
    """
    if not (src.has_exact or src.has_rhs):
        raise TypeError(f"{type(src).__name__} offers neither step_exact() nor rhs()")
    integrator = chosen_integrator(src, integrator)
    if integrator == "exact":
        src.step_exact(ctx, t, dt)
        return
    if integrator in src.own_integrators:
        src.step_integrator(ctx, t, dt, integrator)
        return
    window = ctx.active
    q = ctx.q[:, window]
    _GENERIC[integrator](src, q, ctx.aux[:, window], ctx.x[window], t, dt)
    ctx.q[:, window] = q
