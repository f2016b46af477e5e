#include "io/yuv.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core/hal/hal.hpp>
#include <opencv2/core/hal/intrin.hpp>

namespace doppel::io {

namespace {

constexpr double kKr = 0.299, kKb = 0.114, kKg = 1.0 - kKr - kKb;

// Coefficients are int16 so that SSE2 multiplies eight at a time.
constexpr int16_t fixed(double v, int bits) {
  const double s = v * (1 << bits);
  return static_cast<int16_t>(s >= 0 ? s + 0.5 : s - 0.5);
}

// RGB -> Y'CbCr with 15 fraction bits. The fixed-point error (< 0.012 level) stays well inside
// the margin that makes 4:4:4 -> RGB -> 4:4:4 exact: an RGB rounding error of 0.5 per channel
// moves Y' by at most 0.43 and Cb, Cr by at most 0.44 levels, so they round back to the same
// code.
struct Forward {
  int16_t yr, yg, yb;
  std::array<int16_t, 3> cb, cr;  // weights of R, G, B
  int32_t y_bias;
};

constexpr Forward make_forward(bool full) {
  const double ys = (full ? 255.0 : 219.0) / 255.0, cs = (full ? 255.0 : 224.0) / 255.0;
  Forward f{};
  f.yr = fixed(kKr * ys, 15);
  f.yb = fixed(kKb * ys, 15);
  // Sums that are exact keep greys at their level and free of chroma.
  f.yg = static_cast<int16_t>((full ? 1 << 15 : fixed(ys, 15)) - f.yr - f.yb);
  f.y_bias = ((full ? 0 : 16) << 15) + (1 << 14);
  const int16_t ur = fixed(-kKr / (2 * (1 - kKb)) * cs, 15), ub = fixed(0.5 * cs, 15);
  f.cb = {ur, static_cast<int16_t>(-ur - ub), ub};
  const int16_t vr = fixed(0.5 * cs, 15), vb = fixed(-kKb / (2 * (1 - kKr)) * cs, 15);
  f.cr = {vr, static_cast<int16_t>(-vr - vb), vb};
  return f;
}

constexpr std::array<Forward, 2> kForward = {make_forward(false), make_forward(true)};

// Y' and Cb, Cr in 1/16 steps (what the bilinear weights leave) -> RGB in 2^-17 steps.
struct Inverse {
  int16_t y, y_offset16, vr, ug, vg, ub;
};

constexpr Inverse make_inverse(bool full) {
  const double ys = 255.0 / (full ? 255.0 : 219.0), cs = 255.0 / (full ? 255.0 : 224.0);
  return {fixed(ys, 13),
          static_cast<int16_t>(full ? 0 : 16 * 16),
          fixed(2 * (1 - kKr) * cs, 13),
          fixed(2 * (1 - kKb) * kKb / kKg * cs, 13),
          fixed(2 * (1 - kKr) * kKr / kKg * cs, 13),
          fixed(2 * (1 - kKb) * cs, 13)};
}

constexpr std::array<Inverse, 2> kInverse = {make_inverse(false), make_inverse(true)};

uint8_t clamp8(int32_t v) {
  return static_cast<uint8_t>(std::clamp(v, 0, 255));
}

int32_t luma(const Forward& k, int16_t r, int16_t g, int16_t b) {
  return (k.yr * r + k.yg * g + k.yb * b + k.y_bias) >> 15;
}

// Cb or Cr, rounded, of RGB that carries 2^weight_bits of filter weight (0 for one pixel).
// The conversion is linear, so 4:2:x filters RGB and converts once per chroma sample.
template <int weight_bits>
uint8_t chroma(const std::array<int16_t, 3>& k, int16_t r, int16_t g, int16_t b) {
  constexpr int shift = 15 + weight_bits;
  return clamp8((k[0] * r + k[1] * g + k[2] * b + (128 << shift) + (1 << (shift - 1))) >> shift);
}

// The kernels work on planar rows: x86-64's baseline SSE2 cannot deinterleave bytes, so the
// packed rows go through OpenCV's runtime-dispatched split/merge and the arithmetic vectorises.
struct PlanarRow {
  explicit PlanarRow(int w)
      : data(3 * static_cast<size_t>(w)), b(data.data()), g(b + w), r(g + w) {}
  void split(const uint8_t* bgr, int w) {
    uint8_t* planes[3] = {b, g, r};
    cv::hal::split8u(bgr, planes, w, 3);
  }
  void merge(uint8_t* bgr, int w) const {
    const uint8_t* planes[3] = {b, g, r};
    cv::hal::merge8u(planes, bgr, w, 3);
  }
  std::vector<uint8_t> data;
  uint8_t *b, *g, *r;
};

// The row kernels below run eight or sixteen pixels at a time through OpenCV's universal
// intrinsics (SSE2 on any x86-64), with the same integer arithmetic as the scalar forms they
// finish each row with, so the results are bit-identical.
using cv::v_int16x8;
using cv::v_int32x4;
using cv::v_uint8x16;
using cv::v_uint16x8;

v_int16x8 widen(const uint8_t* p) { return cv::v_reinterpret_as_s16(cv::v_load_expand(p)); }

// a·ka + b·kb + c·kc + bias for eight int16 triples, in two int32 halves.
struct Sum32 {
  v_int32x4 lo, hi;
};
Sum32 weighted3(v_int16x8 a, v_int16x8 b, v_int16x8 c, int16_t ka, int16_t kb, int16_t kc, int32_t bias) {
  const v_int16x8 kab = cv::v_reinterpret_as_s16(cv::v_setall_s32(static_cast<int32_t>(
      static_cast<uint16_t>(ka) | (static_cast<uint32_t>(static_cast<uint16_t>(kb)) << 16))));
  v_int16x8 ab0, ab1;
  cv::v_zip(a, b, ab0, ab1);
  v_int32x4 c0, c1;
  cv::v_mul_expand(c, cv::v_setall_s16(kc), c0, c1);
  const v_int32x4 vb = cv::v_setall_s32(bias);
  return {cv::v_dotprod(ab0, kab, c0 + vb), cv::v_dotprod(ab1, kab, c1 + vb)};
}

// Shifts right, rounds toward −∞ as >> does, and saturates to 0..255 as clamp8 does.
template <int shift>
cv::v_uint8x16 to_u8(const Sum32& a, const Sum32& b) {
  return cv::v_pack_u(cv::v_pack(cv::v_shr<shift>(a.lo), cv::v_shr<shift>(a.hi)),
                      cv::v_pack(cv::v_shr<shift>(b.lo), cv::v_shr<shift>(b.hi)));
}

void luma_row(const PlanarRow& in, int w, const Forward& k, uint8_t* __restrict y) {
  const uint8_t* __restrict bp = in.b;
  const uint8_t* __restrict gp = in.g;
  const uint8_t* __restrict rp = in.r;
  int x = 0;
  for (; x + 16 <= w; x += 16) {
    const Sum32 a = weighted3(widen(rp + x), widen(gp + x), widen(bp + x), k.yr, k.yg, k.yb, k.y_bias);
    const Sum32 b = weighted3(widen(rp + x + 8), widen(gp + x + 8), widen(bp + x + 8), k.yr, k.yg, k.yb, k.y_bias);
    cv::v_store(y + x, to_u8<15>(a, b));
  }
  for (; x < w; ++x) y[x] = static_cast<uint8_t>(luma(k, rp[x], gp[x], bp[x]));
}

void chroma444_row(const PlanarRow& in, int w, const std::array<int16_t, 3>& k,
                   uint8_t* __restrict c) {
  const uint8_t* __restrict bp = in.b;
  const uint8_t* __restrict gp = in.g;
  const uint8_t* __restrict rp = in.r;
  for (int x = 0; x < w; ++x) c[x] = chroma<0>(k, rp[x], gp[x], bp[x]);
}

// RGB in 2^-17 steps, before rounding and clipping.
struct Rgb17 {
  int32_t r, g, b;
};

Rgb17 inverse_pixel(const Inverse& k, int16_t y, int16_t cb16, int16_t cr16) {
  const int16_t ly = static_cast<int16_t>(y * 16 - k.y_offset16);
  const int16_t u = static_cast<int16_t>(cb16 - 128 * 16),
                v = static_cast<int16_t>(cr16 - 128 * 16);
  const int32_t l = k.y * ly + (1 << 16);
  return {l + k.vr * v, l - k.ug * u - k.vg * v, l + k.ub * u};
}

void inverse_row(const uint8_t* __restrict y, const int16_t* __restrict cb16,
                 const int16_t* __restrict cr16, int w, const Inverse& k, PlanarRow& out) {
  uint8_t* __restrict bp = out.b;
  uint8_t* __restrict gp = out.g;
  uint8_t* __restrict rp = out.r;
  const v_int16x8 offset = cv::v_setall_s16(k.y_offset16), neutral = cv::v_setall_s16(128 * 16);
  auto eight = [&](int x, Sum32& r, Sum32& g, Sum32& b) {
    const v_int16x8 ly = cv::v_shl<4>(widen(y + x)) - offset;
    const v_int16x8 u = cv::v_load(cb16 + x) - neutral, v = cv::v_load(cr16 + x) - neutral;
    const v_int16x8 zero = cv::v_setzero_s16();
    r = weighted3(ly, v, zero, k.y, k.vr, 0, 1 << 16);
    g = weighted3(ly, u, v, k.y, static_cast<int16_t>(-k.ug), static_cast<int16_t>(-k.vg), 1 << 16);
    b = weighted3(ly, u, zero, k.y, k.ub, 0, 1 << 16);
  };
  int x = 0;
  for (; x + 16 <= w; x += 16) {
    Sum32 r0, g0, b0, r1, g1, b1;
    eight(x, r0, g0, b0);
    eight(x + 8, r1, g1, b1);
    cv::v_store(rp + x, to_u8<17>(r0, r1));
    cv::v_store(gp + x, to_u8<17>(g0, g1));
    cv::v_store(bp + x, to_u8<17>(b0, b1));
  }
  for (; x < w; ++x) {
    const Rgb17 p = inverse_pixel(k, y[x], cb16[x], cr16[x]);
    bp[x] = clamp8(p.b >> 17);
    gp[x] = clamp8(p.g >> 17);
    rp[x] = clamp8(p.r >> 17);
  }
}

// Rounding RGB moves Y'CbCr by less than half a level, but clipping to 0..255 can move a
// channel by up to 1.6 levels, so a clipped 4:4:4 pixel may not convert back to itself. For
// a colour that came from some RGB there is an RGB within two levels of the unclipped value
// that does; take the nearest such one.
void restore_exact_row(const uint8_t* y, const uint8_t* cb, const uint8_t* cr, int w, bool full,
                       PlanarRow& rgb) {
  const Inverse& ik = kInverse[full];
  const Forward& fk = kForward[full];
  auto converts_back = [&](int x, int red, int green, int blue) {
    const auto r = static_cast<int16_t>(red), g = static_cast<int16_t>(green),
               b = static_cast<int16_t>(blue);
    return luma(fk, r, g, b) == y[x] && chroma<0>(fk.cb, r, g, b) == cb[x] &&
           chroma<0>(fk.cr, r, g, b) == cr[x];
  };
  auto clipped = [](uint8_t v) { return v == 0 || v == 255; };
  for (int x = 0; x < w; ++x) {
    if (!clipped(rgb.r[x]) && !clipped(rgb.g[x]) && !clipped(rgb.b[x])) continue;
    if (converts_back(x, rgb.r[x], rgb.g[x], rgb.b[x])) continue;
    const Rgb17 c =
        inverse_pixel(ik, y[x], static_cast<int16_t>(16 * cb[x]), static_cast<int16_t>(16 * cr[x]));
    auto sq = [](int32_t v17, int v) {
      const double d = (v17 - (1 << 16)) / double(1 << 17) - v;
      return d * d;
    };
    double best = -1;
    for (int r = std::max((c.r >> 17) - 2, 0); r <= std::min((c.r >> 17) + 2, 255); ++r) {
      for (int g = std::max((c.g >> 17) - 2, 0); g <= std::min((c.g >> 17) + 2, 255); ++g) {
        for (int b = std::max((c.b >> 17) - 2, 0); b <= std::min((c.b >> 17) + 2, 255); ++b) {
          const double d = sq(c.r, r) + sq(c.g, g) + sq(c.b, b);
          if ((best < 0 || d < best) && converts_back(x, r, g, b)) {
            best = d;
            rgb.r[x] = static_cast<uint8_t>(r);
            rgb.g[x] = static_cast<uint8_t>(g);
            rgb.b[x] = static_cast<uint8_t>(b);
          }
        }
      }
    }
  }
}

bool centred_horizontally(Chroma c) {
  return c == Chroma::c420jpeg;
}
bool subsampled_vertically(Chroma c) {
  return c == Chroma::c420jpeg || c == Chroma::c420mpeg2 || c == Chroma::c420paldv;
}

// Where chroma row 0 sits, in half luma rows: centred between rows 0 and 1, on row 0 (PAL DV
// Cr) or on row 1 (PAL DV Cb).
int vertical_offset2(Chroma c, bool cr) {
  if (c != Chroma::c420paldv) return 1;
  return cr ? 0 : 2;
}

// Upsampling: the two chroma rows around luma row y and their weights (sum 4).
struct Taps {
  int r0, r1, w0, w1;
};

Taps vertical_taps(Chroma c, bool cr, int y, int rows) {
  if (!subsampled_vertically(c)) return {y, y, 4, 0};
  const int q = 2 * y - vertical_offset2(c, cr);  // luma row y in quarter chroma rows
  const int i0 = q >= 0 ? q / 4 : -((3 - q) / 4);
  const int w1 = q - 4 * i0;
  return {std::clamp(i0, 0, rows - 1), std::clamp(i0 + 1, 0, rows - 1), 4 - w1, w1};
}

void blend_rows(const uint8_t* a, const uint8_t* b, Taps t, int n, int16_t* __restrict out) {
  const v_int16x8 w0 = cv::v_setall_s16(static_cast<int16_t>(t.w0)), w1 = cv::v_setall_s16(static_cast<int16_t>(t.w1));
  int j = 0;
  for (; j + 8 <= n; j += 8) cv::v_store(out + j, cv::v_mul_wrap(widen(a + j), w0) + cv::v_mul_wrap(widen(b + j), w1));
  for (; j < n; ++j) out[j] = static_cast<int16_t>(t.w0 * a[j] + t.w1 * b[j]);
}

// cw samples at weight 4 -> w samples at weight 16. Luma 2k lies a quarter chroma step before
// a centred sample k and 2k+1 a quarter after; co-sited, 2k is on sample k and 2k+1 halfway.
void upsample_row(const int16_t* __restrict c, int cw, int w, Chroma chroma,
                  int16_t* __restrict out) {
  if (chroma == Chroma::c444) {
    for (int x = 0; x < w; ++x) out[x] = 4 * c[x];
    return;
  }
  const bool centred = centred_horizontally(chroma);
  auto at = [&](int k) { return c[std::clamp(k, 0, cw - 1)]; };
  auto pair = [&](int k) {
    if (2 * k < w) out[2 * k] = centred ? 3 * c[k] + at(k - 1) : 4 * c[k];
    if (2 * k + 1 < w) out[2 * k + 1] = centred ? 3 * c[k] + at(k + 1) : 2 * (c[k] + at(k + 1));
  };
  pair(0);
  int k = 1;
  // Eight chroma samples → sixteen luma positions, interleaved even/odd.
  for (; k + 9 <= cw; k += 8) {
    const v_int16x8 here = cv::v_load(c + k), before = cv::v_load(c + k - 1), after = cv::v_load(c + k + 1);
    v_int16x8 even, odd;
    if (centred) {
      const v_int16x8 three = here + here + here;
      even = three + before;
      odd = three + after;
    } else {
      even = cv::v_shl<2>(here);
      odd = cv::v_shl<1>(here + after);
    }
    v_int16x8 lo, hi;
    cv::v_zip(even, odd, lo, hi);
    cv::v_store(out + 2 * k, lo);
    cv::v_store(out + 2 * k + 8, hi);
  }
  if (centred) {
    for (; k < cw - 1; ++k) {
      out[2 * k] = 3 * c[k] + c[k - 1];
      out[2 * k + 1] = 3 * c[k] + c[k + 1];
    }
  } else {
    for (; k < cw - 1; ++k) {
      out[2 * k] = 4 * c[k];
      out[2 * k + 1] = 2 * (c[k] + c[k + 1]);
    }
  }
  if (cw > 1) pair(cw - 1);
}

// Downsampling: a triangle two luma samples wide on each side of the chroma sample, i.e.
// taps 1 3 3 1 around a centred sample and 2 4 2 around a co-sited one (both sum to 8).
void decimate_row(const uint8_t* __restrict c, int w, int cw, bool centred,
                  int16_t* __restrict out) {
  auto at = [&](int x) { return c[std::clamp(x, 0, w - 1)]; };
  auto one = [&](int j) {
    const int x = 2 * j;
    out[j] = static_cast<int16_t>(centred ? at(x - 1) + 3 * (at(x) + at(x + 1)) + at(x + 2)
                                          : 2 * (at(x - 1) + at(x + 1)) + 4 * at(x));
  };
  one(0);
  int j = 1;
  // Sixteen chroma samples from the even and odd luma samples around them.
  for (; j + 17 <= cw && 2 * j + 33 <= w; j += 16) {
    v_uint8x16 left, here, next, right;  // luma 2j−1, 2j, 2j+1, 2j+2 for each of the sixteen
    cv::v_load_deinterleave(c + 2 * j - 1, left, here);
    cv::v_load_deinterleave(c + 2 * j + 1, next, right);
    v_uint16x8 l[2], h[2], n[2], r[2];
    cv::v_expand(left, l[0], l[1]);
    cv::v_expand(here, h[0], h[1]);
    cv::v_expand(next, n[0], n[1]);
    cv::v_expand(right, r[0], r[1]);
    for (int half = 0; half < 2; ++half) {
      const v_uint16x8 sum = centred ? l[half] + r[half] + (h[half] + n[half]) * cv::v_setall_u16(3)
                                     : cv::v_shl<1>(l[half] + n[half]) + cv::v_shl<2>(h[half]);
      cv::v_store(out + j + 8 * half, cv::v_reinterpret_as_s16(sum));
    }
  }
  if (centred) {
    for (; j < cw - 1; ++j) {
      out[j] = static_cast<int16_t>(c[2 * j - 1] + 3 * (c[2 * j] + c[2 * j + 1]) + c[2 * j + 2]);
    }
  } else {
    for (; j < cw - 1; ++j) {
      out[j] = static_cast<int16_t>(2 * (c[2 * j - 1] + c[2 * j + 1]) + 4 * c[2 * j]);
    }
  }
  if (cw > 1) one(cw - 1);
}

// R, G, B of one row of chroma samples, carrying filter weight.
struct RgbRow {
  explicit RgbRow(int n) : r(n), g(n), b(n) {}
  std::vector<int16_t> r, g, b;
};

void decimate_rgb(const PlanarRow& in, int w, int cw, bool centred, RgbRow& out) {
  decimate_row(in.r, w, cw, centred, out.r.data());
  decimate_row(in.g, w, cw, centred, out.g.data());
  decimate_row(in.b, w, cw, centred, out.b.data());
}

template <int weight_bits>
void chroma_row(const RgbRow& in, const std::array<int16_t, 3>& k, int n, uint8_t* __restrict c) {
  const int16_t* __restrict rp = in.r.data();
  const int16_t* __restrict gp = in.g.data();
  const int16_t* __restrict bp = in.b.data();
  constexpr int shift = 15 + weight_bits;
  constexpr int32_t bias = (128 << shift) + (1 << (shift - 1));
  int j = 0;
  for (; j + 16 <= n; j += 16) {
    const Sum32 a = weighted3(cv::v_load(rp + j), cv::v_load(gp + j), cv::v_load(bp + j), k[0], k[1], k[2], bias);
    const Sum32 b = weighted3(cv::v_load(rp + j + 8), cv::v_load(gp + j + 8), cv::v_load(bp + j + 8), k[0], k[1], k[2], bias);
    cv::v_store(c + j, to_u8<shift>(a, b));
  }
  for (; j < n; ++j) c[j] = chroma<weight_bits>(k, rp[j], gp[j], bp[j]);
}

// Vertical triangle taps over luma rows 2i-1 .. 2i+2 for chroma row i (sum 8).
std::array<int16_t, 4> vertical_weights(Chroma c, bool cr) {
  switch (vertical_offset2(c, cr)) {
    case 0:
      return {2, 4, 2, 0};
    case 2:
      return {0, 2, 4, 2};
    default:
      return {1, 3, 3, 1};
  }
}

void vertical_sum(std::array<const int16_t*, 4> rows, std::array<int16_t, 4> w, int n,
                  int16_t* __restrict out) {
  const int16_t* __restrict r0 = rows[0];
  const int16_t* __restrict r1 = rows[1];
  const int16_t* __restrict r2 = rows[2];
  const int16_t* __restrict r3 = rows[3];
  const v_int16x8 w0 = cv::v_setall_s16(w[0]), w1 = cv::v_setall_s16(w[1]), w2 = cv::v_setall_s16(w[2]),
                  w3 = cv::v_setall_s16(w[3]);
  int j = 0;
  for (; j + 8 <= n; j += 8) {
    cv::v_store(out + j, cv::v_mul_wrap(cv::v_load(r0 + j), w0) + cv::v_mul_wrap(cv::v_load(r1 + j), w1) +
                             cv::v_mul_wrap(cv::v_load(r2 + j), w2) + cv::v_mul_wrap(cv::v_load(r3 + j), w3));
  }
  for (; j < n; ++j) {
    out[j] = static_cast<int16_t>(w[0] * r0[j] + w[1] * r1[j] + w[2] * r2[j] + w[3] * r3[j]);
  }
}

void check_size(size_t got, size_t want) {
  if (got != want) {
    throw std::invalid_argument("yuv planes: " + std::to_string(got) + " bytes, expected " +
                                std::to_string(want));
  }
}

// 4:2:0 from BGR: each luma row is converted once and its horizontally filtered RGB kept in
// a ring of the four rows a chroma row needs.
void bgr_to_yuv420(const cv::Mat& bgr, Chroma chroma, const Forward& k, uint8_t* y_plane,
                   uint8_t* cb_plane, uint8_t* cr_plane) {
  const int w = bgr.cols, h = bgr.rows;
  const PlaneSize cs = chroma_plane_size(chroma, w, h);
  const bool centred = centred_horizontally(chroma);
  PlanarRow rgb(w);
  struct Row {
    explicit Row(int n) : rgb(n) {}
    int y = -1;
    RgbRow rgb;
  };
  std::array<Row, 4> ring{Row(cs.width), Row(cs.width), Row(cs.width), Row(cs.width)};
  auto row = [&](int y) -> const RgbRow& {
    y = std::clamp(y, 0, h - 1);
    Row& r = ring[y & 3];
    if (r.y != y) {
      rgb.split(bgr.ptr(y), w);
      luma_row(rgb, w, k, y_plane + static_cast<size_t>(y) * w);
      decimate_rgb(rgb, w, cs.width, centred, r.rgb);
      r.y = y;
    }
    return r.rgb;
  };
  RgbRow sum(cs.width);
  auto filter = [&](const std::array<const RgbRow*, 4>& rows, std::array<int16_t, 4> weights) {
    vertical_sum({rows[0]->r.data(), rows[1]->r.data(), rows[2]->r.data(), rows[3]->r.data()},
                 weights, cs.width, sum.r.data());
    vertical_sum({rows[0]->g.data(), rows[1]->g.data(), rows[2]->g.data(), rows[3]->g.data()},
                 weights, cs.width, sum.g.data());
    vertical_sum({rows[0]->b.data(), rows[1]->b.data(), rows[2]->b.data(), rows[3]->b.data()},
                 weights, cs.width, sum.b.data());
  };
  const auto wb = vertical_weights(chroma, false), wr = vertical_weights(chroma, true);
  for (int i = 0; i < cs.height; ++i) {
    std::array<const RgbRow*, 4> rows;
    for (int t = 0; t < 4; ++t) rows[t] = &row(2 * i - 1 + t);
    const size_t at = static_cast<size_t>(i) * cs.width;
    filter(rows, wb);
    chroma_row<6>(sum, k.cb, cs.width, cb_plane + at);
    if (wr != wb) filter(rows, wr);
    chroma_row<6>(sum, k.cr, cs.width, cr_plane + at);
  }
}

}  // namespace

PlaneSize chroma_plane_size(Chroma chroma, int width, int height) {
  switch (chroma) {
    case Chroma::c444:
      return {width, height};
    case Chroma::c422:
      return {(width + 1) / 2, height};
    case Chroma::mono:
      return {0, 0};
    default:
      return {(width + 1) / 2, (height + 1) / 2};
  }
}

size_t yuv_frame_bytes(Chroma chroma, int width, int height) {
  const PlaneSize c = chroma_plane_size(chroma, width, height);
  return static_cast<size_t>(width) * height + 2 * static_cast<size_t>(c.width) * c.height;
}

void yuv_to_bgr(std::span<const uint8_t> planes, int width, int height, YuvFormat format,
                cv::Mat& bgr) {
  check_size(planes.size(), yuv_frame_bytes(format.chroma, width, height));
  bgr.create(height, width, CV_8UC3);
  if (width == 0 || height == 0) return;
  const Inverse& k = kInverse[format.full_range];
  const Chroma chroma = format.chroma;
  const PlaneSize cs = chroma_plane_size(chroma, width, height);
  const uint8_t* y_plane = planes.data();
  const uint8_t* cb_plane = y_plane + static_cast<size_t>(width) * height;
  const uint8_t* cr_plane = cb_plane + static_cast<size_t>(cs.width) * cs.height;
  std::vector<int16_t> vcb(cs.width), vcr(cs.width);
  std::vector<int16_t> ucb(width, 128 * 16), ucr(width, 128 * 16);  // mono stays neutral
  PlanarRow rgb(width);
  for (int y = 0; y < height; ++y) {
    if (chroma != Chroma::mono) {
      const Taps tb = vertical_taps(chroma, false, y, cs.height);
      const Taps tr = vertical_taps(chroma, true, y, cs.height);
      blend_rows(cb_plane + static_cast<size_t>(tb.r0) * cs.width,
                 cb_plane + static_cast<size_t>(tb.r1) * cs.width, tb, cs.width, vcb.data());
      blend_rows(cr_plane + static_cast<size_t>(tr.r0) * cs.width,
                 cr_plane + static_cast<size_t>(tr.r1) * cs.width, tr, cs.width, vcr.data());
      upsample_row(vcb.data(), cs.width, width, chroma, ucb.data());
      upsample_row(vcr.data(), cs.width, width, chroma, ucr.data());
    }
    const uint8_t* y_row = y_plane + static_cast<size_t>(y) * width;
    inverse_row(y_row, ucb.data(), ucr.data(), width, k, rgb);
    if (chroma == Chroma::c444) {
      const size_t at = static_cast<size_t>(y) * width;
      restore_exact_row(y_row, cb_plane + at, cr_plane + at, width, format.full_range, rgb);
    }
    rgb.merge(bgr.ptr(y), width);
  }
}

void bgr_to_yuv(const cv::Mat& bgr, YuvFormat format, std::span<uint8_t> planes) {
  const int w = bgr.cols, h = bgr.rows;
  const Chroma chroma = format.chroma;
  check_size(planes.size(), yuv_frame_bytes(chroma, w, h));
  if (w == 0 || h == 0) return;
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("bgr_to_yuv: the image is not CV_8UC3");
  const Forward& k = kForward[format.full_range];
  const PlaneSize cs = chroma_plane_size(chroma, w, h);
  uint8_t* y_plane = planes.data();
  uint8_t* cb_plane = y_plane + static_cast<size_t>(w) * h;
  uint8_t* cr_plane = cb_plane + static_cast<size_t>(cs.width) * cs.height;
  if (subsampled_vertically(chroma)) {
    bgr_to_yuv420(bgr, chroma, k, y_plane, cb_plane, cr_plane);
    return;
  }
  PlanarRow rgb(w);
  RgbRow decimated(cs.width);
  for (int y = 0; y < h; ++y) {
    rgb.split(bgr.ptr(y), w);
    luma_row(rgb, w, k, y_plane + static_cast<size_t>(y) * w);
    uint8_t* cb = cb_plane + static_cast<size_t>(y) * cs.width;
    uint8_t* cr = cr_plane + static_cast<size_t>(y) * cs.width;
    if (chroma == Chroma::c444) {
      chroma444_row(rgb, w, k.cb, cb);
      chroma444_row(rgb, w, k.cr, cr);
    } else if (chroma == Chroma::c422) {
      decimate_rgb(rgb, w, cs.width, false, decimated);
      chroma_row<3>(decimated, k.cb, cs.width, cb);
      chroma_row<3>(decimated, k.cr, cs.width, cr);
    }
  }
}

}  // namespace doppel::io
