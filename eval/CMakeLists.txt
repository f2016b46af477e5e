# Measuring doppel against known truth: synthetic landmarks from motion capture, fit and
# retargeting metrics, image metrics, a synthetic textured target (and, later, the paired
# benchmark). It runs the solvers' and the renderer's own code paths, so it sits above them.
doppel_library(eval PUBLIC doppel::core doppel::io doppel::body doppel::solver doppel::render nlohmann_json::nlohmann_json)
