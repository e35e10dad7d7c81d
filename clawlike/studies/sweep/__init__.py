"""Parameter sweeps (``clawlike sweep``): the outer product of varied values, one run each.

A sweep runs one *member* per combination of the ``--vary`` lists and gathers
them into one CF-netCDF file whose coordinates are the varied parameters and
whose variables are the numeric scalars of every member's run summary plus its
final profiles (``surface`` = h + b and ``b`` for shallow-water problems).

Executors
---------
- ``workers=1``: members run one after the other in this process;
- ``workers=N`` (default ``os.cpu_count()``): a local process pool of N
  workers, each reused for many members (forked from this process on Linux, so
  the compiled kernels already loaded here need no reloading);
- ``scheduler="local"``: a dask ``LocalCluster`` of ``workers`` single-threaded
  processes; ``scheduler="tcp://host:port"``: a running dask.distributed
  scheduler (its workers need clawlike installed).

A member's numbers do not depend on the executor: each member is the same
function of its values, ``clawlike.api.run(problem, **values)``, and gives the
numbers ``clawlike run PROBLEM --set ...`` gives with the same values (only
``wall_time_s`` and ``ns_per_cell_step`` depend on the machine).

Robustness
----------
A member that raises (``ClawlikeInputError``, ``NonFiniteStateError``, any
exception) is recorded with NaN values and its message in the string variable
``error``; the others complete. With an output file, each finished member is
written at once to ``OUT.nc.members/member-NNNNN.json`` (written to a
temporary name, then renamed, so a kill never leaves a half-written member)
and ``--resume`` skips the members found there. The final file is assembled
when every member is done, written to ``OUT.nc.tmp`` and renamed to
``OUT.nc``; the sidecar directory is then removed (kept with
``keep_members``). A member lost with its worker (a crash of the process, not
an exception of the run) is reported in ``error`` but not stored, and the
directory is then kept beside the file, so ``--resume`` runs it again.

Modules: :mod:`.plan` (what to run), :mod:`.members` (one member, the sidecar of
finished members), :mod:`.executors` (serial, process pool, dask), :mod:`.dataset`
(assembling and writing the file), :mod:`.driver` (:func:`sweep`, :func:`run_sweep`), :mod:`.plots`
(figures), :mod:`.command` (``clawlike sweep``).
"""

from clawlike.studies.sweep.command import add_parser, cmd_sweep
from clawlike.studies.sweep.dataset import assemble, equal_members
from clawlike.studies.sweep.driver import run_sweep, sweep
from clawlike.studies.sweep.members import members_path, run_member
from clawlike.studies.sweep.plan import SweepPlan, make_plan, parse_vary
from clawlike.studies.sweep.plots import plot_map, plot_sweep

__all__ = ["SweepPlan", "add_parser", "assemble", "cmd_sweep", "equal_members", "make_plan",
           "members_path", "parse_vary", "plot_map", "plot_sweep", "run_member", "run_sweep",
           "sweep"]
