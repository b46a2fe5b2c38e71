"""Process pools start their workers with `spawn`: forking a process whose torch/OpenMP
threads are running can deadlock the child (seen here: dataset workers hung at 0 % CPU)."""

import multiprocessing

SPAWN = multiprocessing.get_context("spawn")
