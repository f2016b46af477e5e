# Test support: the Ceres reference retargeter (retarget_ceres.h) that tests/solver checks doppel's
# own solver against and bench/retarget_bench measures it against. Not part of doppel_solver: the
# command line never runs it.
find_package(Ceres 2.1 REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(doppel_test_support STATIC ${sources})
add_library(doppel::test_support ALIAS doppel_test_support)
target_include_directories(doppel_test_support PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(doppel_test_support PUBLIC doppel::solver Ceres::ceres)
