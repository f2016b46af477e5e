find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per folder under test: tests/<folder>/*.cpp link doppel::<folder>.
add_library(doppel_testing INTERFACE)
target_include_directories(doppel_testing INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(doppel_testing INTERFACE
  DOPPEL_SHARED_DEFAULT="${DOPPEL_SHARED}"
  DOPPEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DOPPEL_CLI="$<TARGET_FILE:doppel>")

foreach(folder core io detect body solver render eval stream apps)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp")
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${folder} ${sources})
  target_link_libraries(test_${folder} PRIVATE doppel::${folder} doppel_testing GTest::gtest_main GTest::gmock)
  if(folder STREQUAL "apps")
    add_dependencies(test_${folder} doppel)
  endif()
  # Labelled by folder; the stream and apps (end-to-end) tests are "the pipeline" that
  # `make tsan` runs under TSan.
  gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${folder})
endforeach()
# Rendering is judged by eval's image metrics (SSIM of re-rendered views); both render and the
# target fit are tested on eval's synthetic textured target.
target_link_libraries(test_render PRIVATE doppel::eval)
target_link_libraries(test_solver PRIVATE doppel::eval)

# The eval CLI test builds small ONNX stand-ins for the LPIPS and I3D networks.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
target_link_libraries(test_apps PRIVATE onnx onnx_proto)
