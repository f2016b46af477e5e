// What ray casting the posed target leaves per pixel, for the texturing to shade: which triangle
// was hit where, how far, and how much of the pixel the body covers (the antialiased silhouette).
#pragma once

#include <opencv2/core.hpp>

namespace doppel::render {

struct HitBuffer {
  cv::Rect area;           // the image pixels the arrays cover (row r, column c = pixel area.y + r, area.x + c)
  // Index into the mesh's render triangles (body::Mesh::triangles), -1 where nothing was hit. Set
  // wherever coverage > 0: the pixel centre's hit, else the hit of one of its subsamples.
  cv::Mat1i triangle;
  // Barycentric (u, v) of that hit, Embree's convention: p = (1 − u − v)·a + u·b + v·c.
  cv::Mat2f barycentric;
  cv::Mat1f depth;         // camera-frame z of the hit, metres; +inf where none
  cv::Mat1f coverage;      // fraction of the pixel the body covers, [0, 1]
};

}  // namespace doppel::render
