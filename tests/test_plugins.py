"""Registries and third-party plugins through real entry-point metadata."""

from __future__ import annotations

import importlib
import sys
import textwrap
import warnings

import numpy as np
import pytest

import clawlike
from clawlike.errors import ClawlikeInputError
from clawlike.registry import problems, riemann_solvers, sources

PLUGIN = textwrap.dedent('''
    from dataclasses import dataclass
    import numpy as np
    from clawlike import Problem, RiemannSolver, SourceTerm, parameter
    from clawlike.boundaries import Periodic

    @dataclass(frozen=True)
    class UpwindAdvection(RiemannSolver):
        """Scalar upwind advection written by a third party (NumPy path only)."""
        num_eqn = 1
        num_waves = 1
        components = ("q",)
        u: float = 1.0

        def solve(self, q_l, q_r, aux_l, aux_r):
            wave = (q_r - q_l)[:, None, :]
            speeds = np.full((1, q_l.shape[1]), self.u)
            apdq = max(self.u, 0.0) * (q_r - q_l)
            amdq = min(self.u, 0.0) * (q_r - q_l)
            return wave, speeds, amdq, apdq

    @dataclass(frozen=True)
    class Decay(SourceTerm):
        changes = ("q",)
        has_exact = True
        rate: float = 1.0

        def step_exact(self, ctx, t, dt):
            ctx.q[:, ctx.active] *= np.exp(-self.rate * dt)

    @dataclass(frozen=True)
    class Bump(Problem):
        """A decaying bump advected around a periodic box."""
        rate: float = parameter(0.5, units="s-1", help="decay rate", minimum=0.0)
        defaults = {"solver": "demo-upwind", "nx": 40, "t_final": 1.0}

        def domain(self):
            return 0.0, 1.0

        def solver_parameters(self):
            return {"u": 1.0}

        def initial_state(self, grid):
            return np.exp(-100 * (grid.centers - 0.5) ** 2)[None], np.zeros((0, grid.num_cells))

        def boundaries(self):
            return Periodic(), Periodic()

        def sources(self, settings):
            return [Decay(rate=self.rate)]
''')

ENTRY_POINTS = textwrap.dedent('''
    [clawlike.problems]
    demo-bump = clawlike_demo_plugin:Bump
    demo-broken = clawlike_demo_plugin:DoesNotExist

    [clawlike.riemann]
    demo-upwind = clawlike_demo_plugin:UpwindAdvection

    [clawlike.sources]
    demo-decay = clawlike_demo_plugin:Decay
''')


@pytest.fixture
def plugin_on_path(tmp_path):
    (tmp_path / "clawlike_demo_plugin.py").write_text(PLUGIN)
    info = tmp_path / "clawlike_demo_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: clawlike-demo-plugin\n"
                                   "Version: 0.1\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    sys.path.insert(0, str(tmp_path))
    importlib.invalidate_caches()
    for registry in (problems, riemann_solvers, sources):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            registry.reload()
        registry.caught = caught
    yield
    sys.path.remove(str(tmp_path))
    sys.modules.pop("clawlike_demo_plugin", None)
    for registry in (problems, riemann_solvers, sources):
        registry._entries = {k: v for k, v in registry._entries.items()
                             if not k.startswith("demo-")}
        registry.reload()


@pytest.mark.validation
def test_external_plugin_registers_and_runs(plugin_on_path):
    assert "demo-bump" in problems.names()
    assert "demo-upwind" in riemann_solvers.names()
    assert "demo-decay" in sources.names()
    result = clawlike.run("demo-bump", frames=1)
    initial = result.frames_q[0].sum()
    # upwind advection conserves the sum; the plugin's decay source scales it exactly
    # (exact solution; 1e-12: round-off of the steps' products)
    np.testing.assert_allclose(result.q.sum(), initial * np.exp(-0.5 * result.t), rtol=1e-12)


def test_broken_plugin_warns_instead_of_crashing(plugin_on_path):
    messages = [str(w.message) for w in problems.caught]
    assert any("demo-broken" in m for m in messages), messages
    assert "demo-broken" not in problems.names()


def test_unknown_name_lists_known_and_suggests():
    with pytest.raises(ClawlikeInputError, match="did you mean 'dam-break'") as info:
        problems.get("dambreak")
    assert "lake-at-rest" in str(info.value)
    with pytest.raises(ClawlikeInputError, match="did you mean 'hlle'"):
        riemann_solvers.get("hlll")


def test_membership_is_by_registered_name():
    assert "dam-break" in problems and "hlle" in riemann_solvers and "rain" not in sources
    assert "raining-column" in sources and "no-such" not in problems


def test_lookup_by_class_returns_the_class():
    cls = problems.get("dam-break")
    assert problems.get(cls) is cls
    result = clawlike.run(cls, nx=50, t_final=0.1, frames=1)
    assert result.summary["problem"] == "dam-break"


@pytest.mark.validation
def test_clawpack_convention_function_runs_a_whole_problem():
    """A Clawpack-style Python Riemann function reproduces the built-in roe solver."""
    from test_riemann_adapter import rp_shallow_roe  # Clawpack's convention

    adapter = clawlike.ClawpackRiemannAdapter(
        function=rp_shallow_roe, problem_data={"grav": 1.0, "dry_tolerance": 1e-6},
        num_eqn=2, num_waves=2, components=("h", "hu"))
    ours = clawlike.run("dam-break", nx=200, frames=1, solver="roe", kernel="numpy")
    theirs = clawlike.run("dam-break", nx=200, frames=1, riemann_solver=adapter)
    # the same Roe formulas in another order of operations: round-off over ~200 steps
    np.testing.assert_allclose(theirs.q, ours.q, rtol=1e-12, atol=1e-14)


def test_mandatory_hooks_are_enforced_at_definition_or_construction():
    """A Problem without initial_state, a solver without solve, or a source that claims an
    exact update it does not define, is refused before it can run."""
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class NoInitialState(clawlike.Problem):
        def domain(self):
            return 0.0, 1.0

    with pytest.raises(TypeError, match="initial_state"):
        NoInitialState()

    @dataclass(frozen=True)
    class NoSolve(clawlike.RiemannSolver):
        num_eqn = 1
        num_waves = 1
        components = ("q",)

    with pytest.raises(TypeError, match="solve"):
        NoSolve()

    with pytest.raises(TypeError, match="defines no step_exact"):
        class ClaimsExact(clawlike.SourceTerm):  # noqa: F841
            has_exact = True
