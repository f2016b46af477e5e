find_package(benchmark REQUIRED)

# Every bench/<name>_bench.cpp is a Google Benchmark program linked against all doppel libraries.
set(libs doppel::stream)
foreach(folder body detect solver render eval)
  if(TARGET doppel_${folder})
    list(APPEND libs doppel::${folder})
  endif()
endforeach()

file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
foreach(src ${sources})
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_link_libraries(${name} PRIVATE ${libs} benchmark::benchmark)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
  target_precompile_headers(${name} REUSE_FROM doppel_core)
endforeach()
# The Ceres reference retargeter is the baseline the banded solver's speed is measured against.
target_link_libraries(retarget_bench PRIVATE doppel::test_support)
