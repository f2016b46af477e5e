find_package(GTest REQUIRED)
include(GoogleTest)
include(doppel_tests)

# Where the tests find the shared data, the checkout and the doppel binary (testing.h).
add_library(doppel_testing STATIC testing_paths.cpp)
target_include_directories(doppel_testing PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(doppel_testing PUBLIC doppel::core GTest::gtest GTest::gmock)
# The test programs reuse this precompiled header (cmake/doppel_library.cmake says why), so they
# compile with its options, DOPPEL_TEST_COMPILE_OPTIONS included (cmake/doppel_tests.cmake).
target_compile_options(doppel_testing PRIVATE ${DOPPEL_TEST_COMPILE_OPTIONS})
target_precompile_headers(doppel_testing PRIVATE ${DOPPEL_PCH_HEADERS} <gtest/gtest.h> <gmock/gmock.h>)
# On the source, not the target: the precompiled header below must not carry them.
set_source_files_properties(testing_paths.cpp PROPERTIES COMPILE_DEFINITIONS
  "DOPPEL_SHARED_DEFAULT=\"${DOPPEL_SHARED}\";DOPPEL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";DOPPEL_CLI=\"$<TARGET_FILE:doppel>\"")

# One build target per tier and extra label (tests_unit, tests_threaded, ...): the programs a
# preset builds (CMakePresets.json).
foreach(group ${DOPPEL_TEST_TIERS} ${DOPPEL_TEST_EXTRA_LABELS})
  add_custom_target(tests_${group})
endforeach()

# Each folder's CMakeLists.txt lists its test sources by tier (cmake/doppel_tests.cmake).
foreach(folder core io batch detect body solver render eval stream apps)
  add_subdirectory(${folder})
endforeach()
