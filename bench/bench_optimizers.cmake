# bench_optimizers: compare with pagmo2's sga / cmaes / pso and NLopt's global algorithms when
# CMake finds them (MMS_BENCH_HAVE_PAGMO / MMS_BENCH_HAVE_NLOPT gate that code).
mms_link_optimizer_peers(${MMS_BENCH_TARGET} MMS_BENCH)
