import os

os.environ.setdefault("MPLBACKEND", "Agg")
# One OpenBLAS thread for the suite and the processes it starts (before numpy is imported): its matrices are small,
# and on the 2-core CI machine BLAS threads only compete with numba's threads, Exudyn and the worker processes the
# tests start. As the benchmarks are run (README, Speed); results agree within the tests' tolerances either way.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
