# Test programs by folder and tier. Every test carries its folder's label and exactly one tier:
#   unit         no files beyond the shared assets (the MakeHuman body, the mocap takes), each test
#                well under 2 s in release
#   integration  a stage or a command on real data (the real photos and clips, the BlazePose models)
#   e2e          whole clips, whole pipelines, bench runs, long convergence studies
# and optionally `sanitize` (an e2e test `make asan` runs because no shorter test reaches its code)
# and `threaded` (the pipeline's threads: `make tsan` runs these). The labels are where the test is
# declared: one program per folder, tier and extra labels, named test_<folder>_<tier>[_<label>...].
#
#   doppel_tests(<folder> <tier> [LABELS sanitize|threaded ...] SOURCES a_test.cpp ...
#                [LINK library ...] [DEPENDS target ...])
#
# doppel_check_test_tiers() (once, after every folder) refuses a test source no call listed, so a
# new test cannot be left untiered.
set(DOPPEL_TEST_TIERS unit integration e2e)
set(DOPPEL_TEST_EXTRA_LABELS sanitize threaded)

function(doppel_tests folder tier)
  cmake_parse_arguments(T "" "" "LABELS;SOURCES;LINK;DEPENDS" ${ARGN})
  if(NOT tier IN_LIST DOPPEL_TEST_TIERS)
    message(FATAL_ERROR "doppel_tests(${folder} ${tier}): the tier is one of ${DOPPEL_TEST_TIERS}")
  endif()
  if(NOT T_SOURCES)
    message(FATAL_ERROR "doppel_tests(${folder} ${tier}): no SOURCES")
  endif()
  set(name test_${folder}_${tier})
  foreach(label ${T_LABELS})
    if(NOT label IN_LIST DOPPEL_TEST_EXTRA_LABELS)
      message(FATAL_ERROR "doppel_tests(${folder} ${tier}): unknown label '${label}' (${DOPPEL_TEST_EXTRA_LABELS})")
    endif()
    string(APPEND name _${label})
  endforeach()
  if("sanitize" IN_LIST T_LABELS AND NOT tier STREQUAL "e2e")
    message(FATAL_ERROR "doppel_tests(${folder} ${tier}): only e2e tests need the sanitize label (make asan runs every unit and integration test)")
  endif()

  set(sources "")
  foreach(src ${T_SOURCES})
    get_filename_component(path "${src}" ABSOLUTE)
    list(APPEND sources "${path}")
  endforeach()
  set_property(GLOBAL APPEND PROPERTY DOPPEL_TIERED_TEST_SOURCES ${sources})

  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE doppel::${folder} doppel_testing GTest::gtest_main GTest::gmock ${T_LINK})
  target_compile_options(${name} PRIVATE ${DOPPEL_TEST_COMPILE_OPTIONS})
  target_precompile_headers(${name} REUSE_FROM doppel_testing)
  if(T_DEPENDS)
    add_dependencies(${name} ${T_DEPENDS})
  endif()
  # gtest_discover_tests writes a property's list as separate words, so the labels are set by a
  # script of our own that ctest reads after the discovered tests (their names in ${name}_TESTS).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  set(labels_script "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  set(labels ${folder} ${tier} ${T_LABELS})
  file(WRITE "${labels_script}"
       "foreach(test IN LISTS ${name}_TESTS)\n"
       "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"${labels}\")\n"
       "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_script}")
  # What a preset builds is chosen by the same labels (CMakePresets.json: asan builds unit,
  # integration and sanitize; tsan builds threaded).
  foreach(group ${tier} ${T_LABELS})
    add_dependencies(tests_${group} ${name})
  endforeach()
endfunction()

function(doppel_check_test_tiers)
  file(GLOB_RECURSE all CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/*_test.cpp")
  get_property(tiered GLOBAL PROPERTY DOPPEL_TIERED_TEST_SOURCES)
  set(untiered "")
  foreach(src ${all})
    list(FIND tiered "${src}" at)
    if(at EQUAL -1)
      file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${src}")
      list(APPEND untiered "${rel}")
    endif()
  endforeach()
  if(untiered)
    list(JOIN untiered ", " list)
    message(FATAL_ERROR "test sources without a tier: ${list}. List each in a doppel_tests() call of "
                        "its folder's CMakeLists.txt (cmake/doppel_tests.cmake says which tier)")
  endif()
  set(counted "")
  foreach(src ${tiered})
    if(src IN_LIST counted)
      file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${src}")
      message(FATAL_ERROR "${rel} is listed in two doppel_tests() calls: a test has exactly one tier")
    endif()
    list(APPEND counted "${src}")
  endforeach()
endfunction()
