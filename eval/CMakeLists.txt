# Measuring doppel against known truth: synthetic landmarks from motion capture, fit and
# retargeting metrics, image metrics under the paper's window of acceptance, a synthetic textured
# target, the synthetic paired benchmark and the paper's tables. It runs the solvers' and the
# renderer's own code paths, so it sits above them; what needs the whole pipeline (bench-paper's
# runs) is in apps/.
doppel_library(eval PUBLIC doppel::core doppel::io doppel::body doppel::solver doppel::render nlohmann_json::nlohmann_json)

# The synthetic benchmark's defaults (configs/synth.toml) are embedded like configs/default.toml.
set(synth_toml "${PROJECT_SOURCE_DIR}/configs/synth.toml")
set(synth_embedded "${CMAKE_CURRENT_BINARY_DIR}/synth_config_toml.cpp")
add_custom_command(
  OUTPUT "${synth_embedded}"
  COMMAND ${CMAKE_COMMAND} -DIN=${synth_toml} -DOUT=${synth_embedded} -DFUNCTION=synth_config_toml -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS "${synth_toml}" "${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake"
  COMMENT "Embedding configs/synth.toml")
target_sources(doppel_eval PRIVATE "${synth_embedded}")
