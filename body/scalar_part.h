// The value of a number that may carry derivatives (a Ceres Jet): templates that run on both
// doubles and Jets use it to decide on values alone, e.g. which of several points is lowest.
#pragma once

#include <ceres/jet.h>

namespace doppel::body {

inline double scalar_part(double x) { return x; }
template <class J, int N>
double scalar_part(const ceres::Jet<J, N>& x) {
  return x.a;
}

}  // namespace doppel::body
