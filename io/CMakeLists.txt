doppel_library(io PUBLIC doppel::core opencv_imgproc opencv_imgcodecs opencv_videoio
               nlohmann_json::nlohmann_json PRIVATE PkgConfig::LIBAV)
