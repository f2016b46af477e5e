// `doppel build-target` on five more real photos (the same code as build_target_cli_test.cpp's two,
// over more people).
#include <gtest/gtest.h>

#include "build_target_photo.h"

namespace doppel::testing {
namespace {

INSTANTIATE_TEST_SUITE_P(RealPhotos, BuildTargetPhoto,
                         ::testing::Values("apose/iper_001_19_1_000.jpg", "apose/iper_009_5_1_000.jpg",
                                           "apose/iper_010_2_1_000.jpg", "apose/iper_012_2_1_000.jpg",
                                           "apose/iper_019_2_1_000.jpg"),
                         BuildTargetPhoto::name);

}  // namespace
}  // namespace doppel::testing
