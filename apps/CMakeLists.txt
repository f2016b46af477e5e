# The subcommands are a library (so end-to-end tests can also call them in-process); main.cpp
# is the executable.
file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM sources "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
add_library(doppel_apps STATIC ${sources})
add_library(doppel::apps ALIAS doppel_apps)
target_include_directories(doppel_apps PUBLIC "${PROJECT_SOURCE_DIR}")
target_precompile_headers(doppel_apps REUSE_FROM doppel_core)
target_link_libraries(doppel_apps PUBLIC doppel::stream doppel::detect doppel::body doppel::solver doppel::render doppel::eval doppel::batch CLI11::CLI11)
target_compile_definitions(doppel_apps PUBLIC DOPPEL_VERSION="${PROJECT_VERSION}")
# CLI11 (Debian's 2.1 is header only) is generated anew in every source that registers options:
# 17 of the 25 s a small command source took under ASan. The sources that use it are compiled as
# one unity source, so it is generated once (13 sources: 267 s of compiling under ASan, one 44 s).
# Their file-local names share one anonymous namespace there: a clash is a compile error.
file(GLOB cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp")
list(APPEND cli_sources "${CMAKE_CURRENT_SOURCE_DIR}/config_options.cpp" "${CMAKE_CURRENT_SOURCE_DIR}/batch_options.cpp")
set_source_files_properties(${cli_sources} PROPERTIES UNITY_GROUP cli)
set_target_properties(doppel_apps PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)

add_executable(doppel main.cpp)
target_link_libraries(doppel PRIVATE doppel::apps)
set_target_properties(doppel PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")

# learned_metrics.cpp adapts user-supplied ONNX models (LPIPS, I3D) with Debian's libonnx-dev
# protobuf classes before detect/ runs them.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
target_link_libraries(doppel_apps PRIVATE onnx onnx_proto)
