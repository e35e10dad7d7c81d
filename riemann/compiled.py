"""Shared pieces of the built-in solvers: each is written once, as a compiled function.

Every built-in Riemann solver is one Numba function per interface (its
*point solver*, in the solver's own module). Its module builds from it:

- ``kernel()``: a loop over the interfaces of ``(q_l, q_r)``, a few lines
  that call the point solver by its global name, and
- ``solve()``: :class:`CompiledSolve` allocates the four output arrays and
  calls that same kernel, so the NumPy-convention entry point and the fast
  path compute the same numbers by construction.

Why a small loop in each module and not one generic loop taking the point
solver as an argument: a function cached to disk by Numba that takes or
closes over another jitted function misses the cache in every new process
(it is recompiled, 0.2-0.8 s each); a module-level cached loop that calls a
module-level jitted function by name is cached (measured, issue #11).

Third-party solvers need none of this: a vectorised NumPy ``solve`` in
Clawpack's convention is enough (:class:`clawlike.riemann_base.RiemannSolver`).
"""

from __future__ import annotations

import numpy as np

from clawlike.jit import callable_kernel, njit

__all__ = ["CompiledSolve", "store_two_waves", "max_speed", "largest_speed", "dispatcher"]


def dispatcher(kernel):
    """What Python calls for a :func:`clawlike.jit.njit` kernel: its Numba dispatcher
    (compiling pending ones), or its entry points compiled ahead of time
    (:func:`clawlike.jit.callable_kernel`).

    Kernels handed to the Simulation are called once per step from Python;
    handing it the dispatcher rather than the placeholder saves a Python call
    each time.
    """
    return callable_kernel(kernel)


class CompiledSolve:
    """Mixin: :meth:`solve` by the solver's compiled :meth:`kernel` (no NumPy twin).

    Put it before :class:`~clawlike.riemann_base.RiemannSolver` in the bases
    of a solver and define :meth:`solve_kernel`; :meth:`kernel` returns the
    same, so a subclass that turns the fast path off (``kernel()`` -> None)
    still solves with the compiled point solver.
    """

    def solve(self, q_l, q_r, aux_l, aux_r):
        """Waves (num_eqn, num_waves, n), speeds (num_waves, n), amdq and apdq (num_eqn, n).

        The arrays are filled by the compiled kernel of :meth:`kernel`; see the
        solver's class Notes for the formulas.
        """
        q_l = np.asarray(q_l, dtype=np.float64)
        q_r = np.asarray(q_r, dtype=np.float64)
        n = q_l.shape[1]
        aux_l = _aux(aux_l, n)
        aux_r = _aux(aux_r, n)
        waves = np.empty((self.num_eqn, self.num_waves, n))
        speeds = np.empty((self.num_waves, n))
        amdq = np.empty((self.num_eqn, n))
        apdq = np.empty((self.num_eqn, n))
        kernel, params = self.solve_kernel()
        kernel(q_l, q_r, aux_l, aux_r, params, waves, speeds, amdq, apdq)
        return waves, speeds, amdq, apdq

    def solve_kernel(self):
        """``(compiled_kernel, params)`` of the solver's point solver (what :meth:`solve` runs)."""
        raise NotImplementedError

    def kernel(self):
        """The fast path: :meth:`solve_kernel` (a subclass may return None to use solve())."""
        return self.solve_kernel()


def _aux(aux, n: int) -> np.ndarray:
    """aux as a float64 array of shape (rows, n); None or an empty array gives (0, n)."""
    if aux is None:
        return np.zeros((0, n))
    aux = np.asarray(aux, dtype=np.float64)
    return aux if aux.ndim == 2 else aux.reshape(-1, n)


@njit(cache=True, error_model="numpy")
def store_two_waves(out, i, waves, speeds, amdq, apdq):
    """Write one interface's results of a two-equation, two-wave solver into column i.

    ``out = (w1_0, w1_1, w2_0, w2_1, s1, s2, amdq_0, amdq_1, apdq_0, apdq_1)``
    (component index after the wave index: ``w1_1`` is component 1 of wave 1).
    """
    (
        waves[0, 0, i],
        waves[1, 0, i],
        waves[0, 1, i],
        waves[1, 1, i],
        speeds[0, i],
        speeds[1, i],
        amdq[0, i],
        amdq[1, i],
        apdq[0, i],
        apdq[1, i],
    ) = out


@njit(cache=True, error_model="numpy")
def max_speed(smax, nan_seen, s1, s2):
    """(max(smax, |s1|, |s2|), nan_seen or s1 or s2 is NaN), without branches."""
    return max(smax, abs(s1), abs(s2)), nan_seen | (s1 != s1) | (s2 != s2)


@njit(cache=True, error_model="numpy")
def largest_speed(s1, s2):
    """max over i of |s1[i]| and |s2[i]| (0 if empty), NaN if any entry is NaN.

    The :func:`max_speed` chain as a pass of its own after a window's solve, whose loop
    it would keep from being vectorised. (Four independent chains measured no faster:
    313 against 298 ns for 470 interfaces.)
    """
    smax = 0.0
    nan_seen = False
    for i in range(s1.shape[0]):
        smax, nan_seen = max_speed(smax, nan_seen, s1[i], s2[i])
    return np.nan if nan_seen else smax
