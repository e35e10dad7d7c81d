"""Basal friction and slope gravity of a granular layer (docs/model.md §3.1).

Two source terms act on the momentum ``hu`` only:

- :class:`CoulombFriction` (``"coulomb-friction"``): slope gravity ``g h sinθ``
  and Coulomb friction of constant coefficient μ, with the exact update over a
  step (the velocity stops exactly and never reverses under friction);
- :class:`PouliquenFriction` (``"pouliquen-friction"``): slope gravity and the
  Pouliquen (1999) friction law μ(h, u), a right-hand side for TR-BDF2.

Velocity is ``u = hu/h`` where ``h > dry_tolerance``; drier cells get ``hu = 0``
(docs/model.md §2: velocity is 0 wherever h ≤ h_dry).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from clawlike.driver_codes import DriverForm
from clawlike.errors import ClawlikeInputError
from clawlike.jit import njit
from clawlike.layout import fortran_flat, is_view
from clawlike.registry import register_source
from clawlike.source_base import SourceContext, SourceTerm
from clawlike.sources.friction_integrators import INTEGRATOR_CODES, coulomb_integrate
from clawlike.sources.pouliquen_trbdf2 import pouliquen_trbdf2

__all__ = ["CoulombFriction", "PouliquenFriction", "coulomb_velocity_update", "POULIQUEN_BETA",
           "coulomb_driver_step", "coulomb_integrator_driver_step", "pouliquen_driver_step"]

DEPTH, MOMENTUM = 0, 1

#: β of the Pouliquen (1999) law (docs/model.md §3.1).
POULIQUEN_BETA = 0.136


def coulomb_velocity_update(u: np.ndarray, drive: float, resist: float, dt: float) -> np.ndarray:
    """Exact solution of ``du/dt = drive − resist·sgn(u)`` after ``dt`` (Filippov sense).

    Parameters
    ----------
    u : ndarray
        Velocities at the start of the step [m s-1].
    drive : float
        Driving acceleration a (slope gravity g sinθ) [m s-2].
    resist : float
        Friction deceleration f = μ g cosθ ≥ 0 [m s-2].
    dt : float
        Step [s].

    Returns
    -------
    ndarray
        Velocities after the step.

    Notes
    -----
    A moving cell (s = sgn u ≠ 0) has acceleration ``a − s f``. If that points
    along the motion, or the velocity does not reach 0 within the step,
    ``u¹ = u + (a − s f) Δt``. Otherwise u reaches 0 at ``τ = |u| / (f − s a)``
    and, from rest, the cell stays at rest while ``|a| ≤ f`` and else moves off
    in the direction of a: ``u¹ = sgn(a) max(|a| − f, 0) (Δt − τ)``. A cell at
    rest is the case τ = 0, so it stays at rest to the bit while |a| ≤ f.

    Examples
    --------
    >>> coulomb_velocity_update(np.array([1.0, 0.1, 0.0, -0.1]), 0.0, 2.0, 0.1).tolist()
    [0.8, 0.0, 0.0, 0.0]
    """
    s = np.sign(u)
    accel = drive - s * resist
    decelerating = s * accel < 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(decelerating, -u / np.where(decelerating, accel, 1.0), 0.0)
    moving_through = (s != 0.0) & (~decelerating | (tau >= dt))
    from_rest = _from_rest(drive, resist)
    return np.where(moving_through, u + accel * dt, from_rest * (dt - tau))


@njit(cache=True, error_model="numpy", inline="always")
def coulomb_momentum(h, hu, drive, resist, from_rest, dry_tolerance, dt):
    """hu after :meth:`CoulombFriction.step_exact`'s step ``dt`` of one cell.

    The operations of :func:`coulomb_velocity_update` and of the NumPy step, in the same
    order, so the results are identical. Written as selects (no branch on the data), and
    a division is only ever taken where its divisor is nonzero (h > dry_tolerance > 0,
    accel ≠ 0 where decelerating), so NumPy's error model changes nothing.
    """
    wet = h > dry_tolerance
    u = hu / h if wet else 0.0
    s = 1.0 if u > 0.0 else (-1.0 if u < 0.0 else (0.0 if u == 0.0 else u))  # np.sign
    accel = drive - s * resist
    decelerating = s * accel < 0.0
    tau = -u / accel if decelerating else 0.0
    moving_through = s != 0.0 and (not decelerating or tau >= dt)
    u1 = u + accel * dt if moving_through else from_rest * (dt - tau)
    return h * u1 if wet else 0.0


@njit(cache=True, error_model="numpy")
def _coulomb_kernel(q, lo, hi, drive, resist, from_rest, dry_tolerance, dt):
    """:meth:`CoulombFriction.step_exact` on cells ``lo:hi`` of ``q`` (Numba), in place.

    For a Fortran-ordered (h, hu) ``q`` (a Simulation's), through its flat view from cell
    ``lo``: h and hu are first copied into two contiguous rows, the cells are updated there
    and hu is copied back. LLVM vectorises the update over contiguous rows with packed
    loads; over the interleaved view it gathered every operand and scattered every
    result (3.1 -> 1.3-1.9 ns a cell on session 9's machine, 468 cells). Else cell by cell.
    The same numbers either way (:func:`coulomb_momentum`).
    """
    flat = fortran_flat(q)
    if q.shape[0] == 2 and is_view(flat, q):
        count = hi - lo
        cells = flat[2 * lo:2 * hi]
        rows = np.empty((2, count))  # (h, hu) de-interleaved into contiguous rows
        depth, momentum = rows[DEPTH], rows[MOMENTUM]
        for k in range(count):
            depth[k] = cells[2 * k + DEPTH]
            momentum[k] = cells[2 * k + MOMENTUM]
        for k in range(count):
            momentum[k] = coulomb_momentum(depth[k], momentum[k], drive, resist, from_rest,
                                           dry_tolerance, dt)
        for k in range(count):
            cells[2 * k + MOMENTUM] = momentum[k]
        return
    for i in range(lo, hi):
        q[MOMENTUM, i] = coulomb_momentum(q[DEPTH, i], q[MOMENTUM, i], drive, resist,
                                          from_rest, dry_tolerance, dt)


@njit(cache=True)
def coulomb_driver_step(q, aux, lo, hi, t, dt, dx, params, state, budget):
    """:meth:`CoulombFriction.step_exact` for the compiled step driver
    (:mod:`clawlike.driver_codes`): ``params = (drive, resist, from_rest, h_dry)``."""
    _coulomb_kernel(q, lo, hi, params[0], params[1], params[2], params[3], dt)
    return 0


@njit(cache=True)
def coulomb_integrator_driver_step(q, aux, lo, hi, t, dt, dx, params, state, budget):
    """:meth:`CoulombFriction.step_integrator` for the compiled step driver:
    ``params = (drive, resist, from_rest, h_dry, integrator code)``."""
    coulomb_integrate(q, lo, hi, params[0], params[1], params[2], params[3], dt,
                      int(params[4]))
    return 0


@njit(cache=True)
def pouliquen_driver_step(q, aux, lo, hi, t, dt, dx, params, state, budget):
    """:meth:`PouliquenFriction.step_integrator` (TR-BDF2) for the compiled step driver:
    ``params = (g, sinθ, cosθ, tanθ1, tanθ2, velocity scale, β/(L_d d), h_dry)``."""
    constants = (params[0], params[1], params[2], params[3], params[4], params[5])
    pouliquen_trbdf2(q, lo, hi, constants, params[6], params[7], dt)
    return 0


def _from_rest(drive: float, resist: float) -> float:
    """Acceleration of a cell starting from rest: sgn(a) max(|a| − f, 0) [m s-2]."""
    return math.copysign(max(abs(drive) - resist, 0.0), drive) if drive else 0.0


def _check_angle(name: str, value: float) -> None:
    if not -90.0 < value < 90.0:
        raise ClawlikeInputError(f"{name} must be in (-90, 90) degrees, got {value}")


@register_source("coulomb-friction")
@dataclass(frozen=True)
class CoulombFriction(SourceTerm):
    """Slope gravity and Coulomb basal friction, exact stopping (docs/model.md §3.1).

    Parameters
    ----------
    g : float
        Gravity [m s-2].
    slope : float
        Channel inclination θ [degree]; positive accelerates towards +x.
    mu : float
        Coulomb coefficient μ = tan δ [1], ≥ 0.
    dry_tolerance : float
        h_dry [m]: cells with h ≤ h_dry have no velocity (hu set to 0).

    Notes
    -----
    With the hyperbolic part applied by splitting, the driving force of the
    source step is the slope gravity a = g sinθ, and the friction deceleration is
    f = μ g cosθ. In each wet cell u = hu/h is advanced by the exact solution of
    ``du/dt = a − f sgn(u)`` (:func:`coulomb_velocity_update`) and
    ``hu ← h u¹``; h is unchanged.

    :meth:`rhs` is the plain right-hand side ``(0, h (a − f sgn u))`` with
    ``sgn 0 = 0`` and, at rest, ``0`` while |a| ≤ f. The integrators a run
    can choose (``euler``, ``rk2``, ``trbdf2``) are the term's own compiled
    per-cell kernels (:func:`~clawlike.sources.friction_integrators.coulomb_integrate`):
    they treat the sign at rest as set-valued, so a cell whose velocity would
    change sign within a step while |a| ≤ f stops exactly, and the material
    is seen to be static whatever the integrator.

    References
    ----------
    Savage & Hutter (1989), J. Fluid Mech. 199; Mangeney et al. (2000), Pure
    Appl. Geophys. 157, eq. 2; Doyle et al. (2007), Phys. Fluids 19, eq. 2.
    """

    changes: ClassVar[tuple[str, ...]] = ("hu",)
    has_exact: ClassVar[bool] = True
    has_rhs: ClassVar[bool] = True
    own_integrators: ClassVar[tuple[str, ...]] = ("euler", "rk2", "trbdf2")

    g: float = 9.81
    slope: float = 0.0
    mu: float = 0.0
    dry_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        _check_angle("slope", self.slope)
        if not self.mu >= 0.0:
            raise ClawlikeInputError(f"mu must be >= 0, got {self.mu}")
        # per-run constants, computed once (the dataclass is frozen)
        drive = self.g * math.sin(math.radians(self.slope))
        resist = self.mu * self.g * math.cos(math.radians(self.slope))
        object.__setattr__(self, "_constants", (drive, resist, _from_rest(drive, resist)))

    @property
    def drive(self) -> float:
        """Slope gravity g sinθ [m s-2]."""
        return self._constants[0]

    @property
    def resist(self) -> float:
        """Friction deceleration μ g cosθ [m s-2]."""
        return self._constants[1]

    def step_exact(self, ctx: SourceContext, t: float, dt: float) -> None:
        if ctx.compiled:
            active = ctx.active
            drive, resist, from_rest = self._constants
            _coulomb_kernel(
                ctx.q, active.start, active.stop, drive, resist, from_rest, self.dry_tolerance, dt
            )
            return
        h = ctx.q[DEPTH, ctx.active]
        hu = ctx.q[MOMENTUM, ctx.active]
        wet = h > self.dry_tolerance
        u = np.where(wet, hu / np.where(wet, h, 1.0), 0.0)
        u1 = coulomb_velocity_update(u, self.drive, self.resist, dt)
        hu[...] = np.where(wet, h * u1, 0.0)

    def driver_form(self, grid, memory) -> DriverForm:
        """The exact step in the compiled step driver (:func:`coulomb_driver_step`)."""
        return DriverForm(coulomb_driver_step,
                          np.array([*self._constants, self.dry_tolerance]), np.zeros(1))

    def integrator_driver_form(self, grid, memory, integrator: str) -> DriverForm:
        """:meth:`step_integrator` in the compiled step driver
        (:func:`coulomb_integrator_driver_step`)."""
        return DriverForm(coulomb_integrator_driver_step,
                          np.array([*self._constants, self.dry_tolerance,
                                    INTEGRATOR_CODES[integrator]]), np.zeros(1))

    def step_integrator(self, ctx: SourceContext, t: float, dt: float, integrator: str) -> None:
        """Advance over [t, t + dt] with ``euler``, ``rk2`` or ``trbdf2`` (see Notes)."""
        kernel = coulomb_integrate if ctx.compiled else coulomb_integrate.py_func
        drive, resist, from_rest = self._constants
        kernel(ctx.q, ctx.active.start, ctx.active.stop, drive, resist, from_rest,
               self.dry_tolerance, dt, INTEGRATOR_CODES[integrator])

    def rhs(self, q: np.ndarray, aux: np.ndarray, x: np.ndarray, t: float) -> np.ndarray:
        h, hu = q[DEPTH], q[MOMENTUM]
        wet = h > self.dry_tolerance
        u = np.where(wet, hu / np.where(wet, h, 1.0), 0.0)
        drive, resist = self.drive, self.resist
        accel = np.where(
            u != 0.0,
            drive - resist * np.sign(u),
            math.copysign(max(abs(drive) - resist, 0.0), drive),
        )
        out = np.zeros_like(q)
        out[MOMENTUM] = np.where(wet, h * accel, 0.0)
        return out


@register_source("pouliquen-friction")
@dataclass(frozen=True)
class PouliquenFriction(SourceTerm):
    """Slope gravity and the Pouliquen (1999) friction law (docs/model.md §3.1).

    Parameters
    ----------
    g : float
        Gravity [m s-2].
    slope : float
        Channel inclination θ [degree].
    theta1, theta2 : float
        Friction angles of the law [degree], θ1 < θ2: μ → tanθ1 at rest and
        tanθ2 at high Froude number.
    L_d : float
        Dimensionless length L of the law, in grain diameters [1].
    d : float
        Grain diameter [m].
    velocity_scale : float
        u_r [m s-1] of the regularised sign ``u / sqrt(u² + u_r²)`` (the
        implicit integrator needs a differentiable right-hand side).
    dry_tolerance : float
        h_dry [m].

    Notes
    -----
    Right-hand side only (preferred integrator ``trbdf2``)::

        ψ_h  = 0
        ψ_hu = h (g sinθ − μ(h, u) g cosθ s(u)),
        μ(h, u) = tanθ1 + (tanθ2 − tanθ1) exp(−β h √(g h) / (L_d d |u|)),  β = 0.136

    with s(u) = u / √(u² + u_r²). Cells with h ≤ h_dry get ψ = 0.

    TR-BDF2 is the term's own compiled per-cell kernel
    (:func:`~clawlike.sources.pouliquen_trbdf2.pouliquen_trbdf2`): h is
    constant over the step, so each implicit stage is a scalar Newton
    iteration on the analytic ∂ψ_hu/∂hu.

    References
    ----------
    Pouliquen (1999), Phys. Fluids 11, 542; Pouliquen & Forterre (2002),
    J. Fluid Mech. 453, 133 (depth-averaged form).
    """

    changes: ClassVar[tuple[str, ...]] = ("hu",)
    has_exact: ClassVar[bool] = False
    has_rhs: ClassVar[bool] = True
    own_integrators: ClassVar[tuple[str, ...]] = ("trbdf2",)

    g: float = 9.81
    slope: float = 0.0
    theta1: float = 21.0
    theta2: float = 33.0
    L_d: float = 1.0
    d: float = 3e-4
    velocity_scale: float = 1e-3
    dry_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        _check_angle("slope", self.slope)
        if not 0.0 <= self.theta1 < self.theta2 < 90.0:
            raise ClawlikeInputError(
                f"need 0 <= theta1 < theta2 < 90 degrees, got {self.theta1}, {self.theta2}"
            )
        if not (self.L_d > 0 and self.d > 0 and self.velocity_scale > 0):
            raise ClawlikeInputError("L_d, d and velocity_scale must be positive")
        # the kernel's constants, computed once (the dataclass is frozen)
        theta = math.radians(self.slope)
        constants = (float(self.g), math.sin(theta), math.cos(theta),
                     math.tan(math.radians(self.theta1)), math.tan(math.radians(self.theta2)),
                     float(self.velocity_scale))
        object.__setattr__(self, "_kernel_constants",
                           (constants, POULIQUEN_BETA / (self.L_d * self.d)))

    def preferred_integrator(self) -> str:
        return "trbdf2"

    def integrator_driver_form(self, grid, memory, integrator: str) -> DriverForm:
        """:meth:`step_integrator` in the compiled step driver (:func:`pouliquen_driver_step`)."""
        constants, beta_over_ld = self._kernel_constants
        return DriverForm(pouliquen_driver_step,
                          np.array([*constants, beta_over_ld, self.dry_tolerance]), np.zeros(1))

    def step_integrator(self, ctx: SourceContext, t: float, dt: float, integrator: str) -> None:
        """One TR-BDF2 step over [t, t + dt] on the active cells (compiled)."""
        constants, beta_over_ld = self._kernel_constants
        kernel = pouliquen_trbdf2 if ctx.compiled else pouliquen_trbdf2.py_func
        kernel(ctx.q, ctx.active.start, ctx.active.stop, constants, beta_over_ld,
               self.dry_tolerance, dt)

    def friction_coefficient(self, h: np.ndarray, u: np.ndarray) -> np.ndarray:
        """μ(h, u) of the Pouliquen law [1] (tanθ1 where u = 0)."""
        tan1 = math.tan(math.radians(self.theta1))
        tan2 = math.tan(math.radians(self.theta2))
        hp = np.maximum(h, 0.0)
        speed = np.abs(u)
        moving = speed > 0.0
        with np.errstate(divide="ignore", over="ignore"):
            ratio = (
                POULIQUEN_BETA
                * hp
                * np.sqrt(self.g * hp)
                / (self.L_d * self.d * np.where(moving, speed, 1.0))
            )
        return tan1 + (tan2 - tan1) * np.where(moving, np.exp(-ratio), 0.0)

    def rhs(self, q: np.ndarray, aux: np.ndarray, x: np.ndarray, t: float) -> np.ndarray:
        h, hu = q[DEPTH], q[MOMENTUM]
        wet = h > self.dry_tolerance
        u = np.where(wet, hu / np.where(wet, h, 1.0), 0.0)
        theta = math.radians(self.slope)
        mu = self.friction_coefficient(h, u)
        sign = u / np.sqrt(u * u + self.velocity_scale**2)
        out = np.zeros_like(q)
        out[MOMENTUM] = np.where(
            wet, h * self.g * (math.sin(theta) - mu * math.cos(theta) * sign), 0.0
        )
        return out
