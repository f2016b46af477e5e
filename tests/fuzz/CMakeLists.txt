# Each <name>_fuzz.cpp defines LLVMFuzzerTestOneInput. With DOPPEL_BUILD_FUZZ (clang, the `fuzz`
# preset) it becomes a libFuzzer binary; otherwise a replay program that runs the checked-in
# corpus/<name>/ through it as a regular test, so every build exercises the same inputs.
file(GLOB targets CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp")
add_custom_target(fuzzers)
foreach(src ${targets})
  get_filename_component(name "${src}" NAME_WE)
  if(DOPPEL_BUILD_FUZZ)
    add_executable(${name} "${src}")
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} "${src}" replay_main.cpp)
    add_test(NAME ${name}_corpus COMMAND ${name} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
    # A checked-in corpus, no other file: unit tier (cmake/doppel_tests.cmake).
    set_tests_properties(${name}_corpus PROPERTIES LABELS "fuzz;unit")
    add_dependencies(tests_unit ${name})
  endif()
  target_link_libraries(${name} PRIVATE doppel::io doppel::detect doppel::batch)
  # The shape parser needs the body model's shape space.
  if(name STREQUAL "shape_fuzz")
    target_link_libraries(${name} PRIVATE doppel::body)
  endif()
  add_dependencies(fuzzers ${name})
endforeach()
