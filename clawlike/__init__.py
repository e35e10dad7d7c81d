"""clawlike: 1D finite-volume wave propagation in LeVeque's form, with granular flows.

Quick use::

    >>> import clawlike
    >>> result = clawlike.run("dam-break", nx=100, t_final=0.2, frames=1)
    >>> result.summary["cells"]
    100
"""

from clawlike.api import configure, load_config, run, simulation  # noqa: E402
from clawlike.errors import (  # noqa: E402
    ClawlikeInputError,
    NonFiniteStateError,
    RunFailedError,
    StepLimitError,
)
from clawlike.grid import Grid  # noqa: E402
from clawlike.problem import Monitor, Problem, parameter  # noqa: E402
from clawlike.provenance import NUMERICS_VERSION, __version__  # noqa: E402
from clawlike.registry import (  # noqa: E402
    register_problem,
    register_riemann,
    register_source,
)
from clawlike.riemann_base import ClawpackRiemannAdapter, RiemannSolver  # noqa: E402
from clawlike.settings import RunSettings  # noqa: E402
from clawlike.source_base import SourceContext, SourceTerm  # noqa: E402
from clawlike.timeloop import RunResult, Simulation  # noqa: E402
from clawlike.timeloop.result import set_dataset_converter  # noqa: E402
from clawlike.xarray_hook import register_when_imported  # noqa: E402

register_when_imported()  # ds.claw, without importing xarray before it is needed
# RunResult.to_dataset: the IO package's converter, imported when first asked for
set_dataset_converter("clawlike.io.dataset:result_to_dataset")


def __getattr__(name: str):
    """``open_run``, ``open_sweep`` and ``result_to_dataset`` load clawlike.io (xarray,
    netCDF4) on first use."""
    if name in ("open_run", "open_sweep", "result_to_dataset"):
        from clawlike import io

        return getattr(io, name)
    raise AttributeError(f"module 'clawlike' has no attribute {name!r}")



def sweep(problem, vary, values=None, **options):
    """Run ``problem`` over the outer product of the ``vary`` values; an :class:`xarray.Dataset`.

    The Python form of ``clawlike sweep`` (see :func:`clawlike.studies.sweep.sweep`
    for the options: ``workers``, ``scheduler``, ``output``, ``fields`` ...).

    >>> import clawlike
    >>> ds = clawlike.sweep("dam-break", {"h_left": [2.0, 3.0]}, {"nx": 40}, workers=1)
    >>> ds.sizes["h_left"]
    2
    """
    from clawlike.studies.sweep import sweep as run_sweep

    return run_sweep(problem, vary, values, **options)


__all__ = [
    "ClawlikeInputError", "ClawpackRiemannAdapter", "Grid", "Monitor", "NonFiniteStateError",
    "Problem", "RiemannSolver", "RunFailedError", "RunResult", "RunSettings", "Simulation",
    "SourceContext", "SourceTerm", "StepLimitError", "configure", "load_config", "open_run",
    "open_sweep", "parameter", "register_problem", "register_riemann", "register_source",
    "result_to_dataset", "run", "simulation", "sweep", "NUMERICS_VERSION", "__version__",
]
