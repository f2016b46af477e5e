# The subcommands are a library (so end-to-end tests can also call them in-process); main.cpp
# is the executable.
file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM sources "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
add_library(doppel_apps STATIC ${sources})
add_library(doppel::apps ALIAS doppel_apps)
target_include_directories(doppel_apps PUBLIC "${PROJECT_SOURCE_DIR}")
target_precompile_headers(doppel_apps REUSE_FROM doppel_core)
target_link_libraries(doppel_apps PUBLIC doppel::stream doppel::detect doppel::body doppel::solver doppel::render doppel::eval CLI11::CLI11)
target_compile_definitions(doppel_apps PUBLIC DOPPEL_VERSION="${PROJECT_VERSION}")

add_executable(doppel main.cpp)
target_link_libraries(doppel PRIVATE doppel::apps)
set_target_properties(doppel PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")

# learned_metrics.cpp adapts user-supplied ONNX models (LPIPS, I3D) with Debian's libonnx-dev
# protobuf classes before detect/ runs them.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
target_link_libraries(doppel_apps PRIVATE onnx onnx_proto)
