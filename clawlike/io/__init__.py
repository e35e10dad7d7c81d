"""Input and output of runs: CF-1.11 netCDF files, the in-memory dataset, ``ds.claw``.

Modules
-------
configuration
    the run's configuration as TOML (the ``configuration`` attribute)
metadata
    CF metadata: variable names, units, long names, global attributes
writer
    the frame writer (each frame synced before its checkpoint)
classic
    :func:`write_classic`: an in-memory dataset to a classic file, in one define phase
reader
    checked opening, complete frames, :func:`open_run`, :func:`describe_file`
dataset
    :func:`result_to_dataset` for a run held in memory
runfile
    :func:`run_to_file`: partial file, resume, atomic publication
signals
    SIGINT/SIGTERM deferred while a frame is written
accessor
    the ``ds.claw`` accessor (registered when xarray is first imported, by
    :mod:`clawlike.xarray_hook`: writing a run's file needs netCDF4 only)

The time loop (:mod:`clawlike.timeloop`) knows nothing of files: it calls the
``on_frame`` callback it is given, which :func:`run_to_file` supplies.
"""

from clawlike.io.configuration import configuration_text
from clawlike.io.dataset import result_to_dataset
from clawlike.io.reader import (
    configuration_from_file,
    describe_file,
    open_run,
    open_sweep,
    provenance_from_file,
)
from clawlike.io.runfile import partial_path, run_to_file
from clawlike.io.signals import RunInterrupted

__all__ = [
    "RunInterrupted",
    "configuration_from_file",
    "configuration_text",
    "describe_file",
    "open_run",
    "open_sweep",
    "partial_path",
    "provenance_from_file",
    "result_to_dataset",
    "run_to_file",
]
