# Test support: the Ceres reference retargeter (retarget_ceres.h) that tests/solver checks doppel's
# own solver against and bench/retarget_bench measures it against. Not part of doppel_solver: the
# command line never runs it.
find_package(Ceres 2.1 REQUIRED)
doppel_library(test_support PUBLIC doppel::solver Ceres::ceres)
