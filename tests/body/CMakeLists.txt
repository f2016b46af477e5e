# export_test reads the written glTF back with tinygltf, the loader viewers share.
doppel_tests(body unit SOURCES body_model_test.cpp bvh_retarget_test.cpp export_test.cpp landmarks_test.cpp
             motion_bvh_test.cpp pose_jacobian_test.cpp shape_fit_test.cpp shape_spec_test.cpp twist_test.cpp
             LINK TinyGLTF::TinyGLTF)
