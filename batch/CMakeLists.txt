doppel_library(batch PUBLIC doppel::core)
