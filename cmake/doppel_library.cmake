# One library per folder: every .cpp in the folder is a source; headers are included as
# "folder/file.h" from the project root.
#
# Precompiled headers: the heavy headers nearly every source includes are parsed once, by
# doppel_core, and every other library (and doppel_apps) reuses that precompiled header; the test
# programs reuse doppel_testing's, which adds GoogleTest (tests/CMakeLists.txt). The reusing targets
# must compile with the same options; their extra definitions (Ceres', onnx's) do not touch these
# headers. CMAKE_DISABLE_PRECOMPILE_HEADERS turns it off (the clang fuzz preset).
set(DOPPEL_PCH_HEADERS
  <algorithm> <array> <cmath> <cstdint> <filesystem> <fstream> <functional> <map> <memory> <optional>
  <string> <vector> <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <opencv2/imgproc.hpp>
  <nlohmann/json.hpp> <fmt/format.h>)

function(doppel_library name)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  add_library(doppel_${name} STATIC ${sources})
  add_library(doppel::${name} ALIAS doppel_${name})
  target_include_directories(doppel_${name} PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(doppel_${name} ${ARGN})
  if(name STREQUAL "core")
    target_precompile_headers(doppel_core PRIVATE ${DOPPEL_PCH_HEADERS})
  else()
    target_precompile_headers(doppel_${name} REUSE_FROM doppel_core)
  endif()
endfunction()
