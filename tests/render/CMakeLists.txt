# Rendering is judged by eval's image metrics (SSIM of re-rendered views) on eval's synthetic
# textured target.
doppel_tests(render unit LINK doppel::eval SOURCES body_overlay_test.cpp clean_plate_test.cpp compositing_test.cpp
             ray_caster_test.cpp render_stage_test.cpp texturing_test.cpp)
doppel_tests(render integration LINK doppel::eval SOURCES build_target_test.cpp)
