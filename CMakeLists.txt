cmake_minimum_required(VERSION 3.25)
project(doppel VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DOPPEL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DOPPEL_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DOPPEL_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# Compile options of the test programs only, after CMAKE_CXX_FLAGS (so they win), e.g. -O0 in the
# asan preset: the test sources compile in about half the time there, and what the tests exercise
# is in the libraries, which keep the preset's -O1.
set(DOPPEL_TEST_COMPILE_OPTIONS "" CACHE STRING "Extra compile options of the test programs")

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio photo)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
# tinygltf: Debian builds it as a shared library with a CMake package (its README.Debian), so no
# source here compiles the header's implementation.
find_package(TinyGLTF REQUIRED)
find_package(Threads REQUIRED)
# FFmpeg's own libraries, for the H.264 file sink (OpenCV's writer cannot set libx264's preset).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
find_path(READERWRITERQUEUE_INCLUDE_DIR readerwriterqueue/readerwritercircularbuffer.h REQUIRED)

# Where the read-only shared data lives (tests, demo); overridable at configure and run time.
set(DOPPEL_SHARED "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Path to the shared data folder")

include(cmake/doppel_library.cmake)

# onnxruntime (ONNXRUNTIME_ROOT: a release or the npm package) is optional: without it detect/
# runs its models through OpenCV's cv::dnn only.
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
find_package(OnnxRuntime)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(batch)
add_subdirectory(detect)
add_subdirectory(body)
add_subdirectory(solver)
add_subdirectory(render)
add_subdirectory(eval)
add_subdirectory(stream)
add_subdirectory(apps)

if(DOPPEL_BUILD_TESTS OR DOPPEL_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()
if(DOPPEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DOPPEL_BUILD_TESTS OR DOPPEL_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(DOPPEL_BUILD_TESTS)
  doppel_check_test_tiers()
endif()
if(DOPPEL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
