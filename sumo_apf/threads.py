"""One BLAS/OpenMP thread per process: an episode's matrices are small (the MPC's are 11 x 11),
so threads only add synchronisation, and N processes x N threads oversubscribe the cores.
Measured on ``sumo-apf scenario``: 5.5 s of CPU for 4.8 s of wall time with numpy's default
threads, 4.5 s with one."""
from __future__ import annotations

import os

#: What the sweep's worker processes get (Dask's nanny sets the same for its workers), and what
#: the command line sets for itself where the user has not.
ONE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def use_one_thread() -> None:
    """Sets :data:`ONE_THREAD_ENV` where unset; effective only before numpy is first imported
    (the BLAS libraries read it once, at load)."""
    for key, value in ONE_THREAD_ENV.items():
        os.environ.setdefault(key, value)
