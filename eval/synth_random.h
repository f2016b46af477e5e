// Draws for the synthetic benchmark. SplitMix64 and plain arithmetic instead of <random>'s
// distributions, whose output the standard leaves to each library: a seed then gives the same
// actors and scenes with any compiler.
#pragma once

#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace doppel::eval {

class SynthRandom {
 public:
  // Independent streams of one seed: `stream` names what is drawn (an actor, a scene), so that
  // adding an actor does not change the others.
  SynthRandom(uint64_t seed, uint64_t stream) : state_(seed * 0x9E3779B97F4A7C15ull + stream * 0xD1B54A32D192ED03ull) {
    next();
  }
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo = 0, double hi = 1) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  int index(int n) { return static_cast<int>(next() % static_cast<uint64_t>(n)); }

 private:
  uint64_t state_;
};

// BGR of a hue in turns [0, 1), saturation and value in [0, 1].
inline cv::Vec3b hsv_colour(double hue, double saturation, double value) {
  const double h = 6 * (hue - std::floor(hue));
  const int sector = static_cast<int>(h) % 6;
  const double f = h - std::floor(h);
  const double p = value * (1 - saturation), q = value * (1 - saturation * f), t = value * (1 - saturation * (1 - f));
  double r = value, g = t, b = p;
  switch (sector) {
    case 1: r = q; g = value; b = p; break;
    case 2: r = p; g = value; b = t; break;
    case 3: r = p; g = q; b = value; break;
    case 4: r = t; g = p; b = value; break;
    case 5: r = value; g = p; b = q; break;
    default: break;
  }
  auto byte = [](double x) { return cv::saturate_cast<uchar>(std::lround(255 * x)); };
  return {byte(b), byte(g), byte(r)};
}

// `c` scaled by `factor` (lighting), each channel rounded and clamped.
inline cv::Vec3b scaled(const cv::Vec3b& c, double factor) {
  return {cv::saturate_cast<uchar>(std::lround(c[0] * factor)), cv::saturate_cast<uchar>(std::lround(c[1] * factor)),
          cv::saturate_cast<uchar>(std::lround(c[2] * factor))};
}

}  // namespace doppel::eval
