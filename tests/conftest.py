import os

os.environ.setdefault("MPLBACKEND", "Agg")
# One OpenBLAS thread for the suite and the processes it starts (before numpy is imported): its matrices are small,
# and on the 2-core CI machine BLAS threads only compete with numba's threads, Exudyn and the worker processes the
# tests start (the suite measured 9:23 with it against 11:56 without, same commit; results agree within the tests'
# tolerances either way). As the benchmarks are run (README, Speed).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
