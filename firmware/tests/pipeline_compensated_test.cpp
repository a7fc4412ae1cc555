// The reconstruction's normal equations are compensated float pairs (pipeline/compensated.h),
// not doubles (the M4F has no double FPU). These pin what that must keep: each product of two
// floats exact, sums over thousands of rows as good as double ones (where plain float sums are
// not), and NormalEq's entries equal to double sums of the same rows.
#include <gtest/gtest.h>

#include <math.h>
#include <stdint.h>

#include "moladis/core/pipeline/clipping.h"
#include "moladis/core/pipeline/compensated.h"

namespace moladis {
namespace {

using core::pipeline::CompensatedSum;
using core::pipeline::NormalEq;

// A deterministic float in [-scale, scale) (xorshift32).
struct Rng {
  uint32_t state = 2463534242u;
  float next(float scale) {
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return scale * (static_cast<float>(state >> 8) / 8388608.0f - 1.0f);
  }
};

TEST(CompensatedSum, AProductOfTwoFloatsIsKeptExactly) {
  // (1 + 2^-12)^2 = 1 + 2^-11 + 2^-24: 25 significant bits, one more than a float holds.
  const float a = 1.0f + ldexpf(1.0f, -12);
  CompensatedSum s = {0.0f, 0.0f};
  s.addProduct(a, a);
  const double exact = 1.0 + ldexp(1.0, -11) + ldexp(1.0, -24);
  EXPECT_EQ(s.value(), exact) << "expected the product exact, got an error of " << s.value() - exact;
  EXPECT_NE(static_cast<double>(a * a), exact) << "the case must be one a float product rounds";
}

TEST(CompensatedSum, ThousandsOfRowsSumAsWellAsADoubleAndFarBetterThanAFloat) {
  // What the fits accumulate: products of O(1) and O(100) values over ~1,500 rows, mostly
  // positive (a diagonal) or mixed (off-diagonal), against a long double reference.
  for (const bool positive : {true, false}) {
    Rng rng;
    CompensatedSum s = {0.0f, 0.0f};
    float plain = 0.0f;
    double dbl = 0.0;
    long double exact = 0.0L;
    for (int i = 0; i < 5000; ++i) {
      const float a = rng.next(1.0f), b = positive ? a * 120.0f : rng.next(120.0f);
      s.addProduct(a, b);
      plain += a * b;
      dbl += static_cast<double>(a) * static_cast<double>(b);
      exact += static_cast<long double>(a) * static_cast<long double>(b);
    }
    const double size = static_cast<double>(fabsl(exact));
    const double err = static_cast<double>(fabsl(static_cast<long double>(s.value()) - exact)) / size;
    const double err_double = static_cast<double>(fabsl(static_cast<long double>(dbl) - exact)) / size;
    const double err_float = static_cast<double>(fabsl(static_cast<long double>(plain) - exact)) / size;
    EXPECT_LT(err, 1e-12) << (positive ? "positive" : "mixed") << " terms: compensated " << err << ", double "
                          << err_double << ", float " << err_float;
    EXPECT_GT(err_float, 1e-8) << "a plain float sum must be visibly worse here, or the case tests nothing";
  }
}

TEST(CompensatedSum, MergingTwoSumsKeepsBothLowParts) {
  Rng rng;
  CompensatedSum a = {0.0f, 0.0f}, b = {0.0f, 0.0f};
  long double exact = 0.0L;
  for (int i = 0; i < 2000; ++i) {
    const float x = rng.next(3.0f), y = rng.next(7.0f);
    (i % 2 ? a : b).addProduct(x, y);
    exact += static_cast<long double>(x) * static_cast<long double>(y);
  }
  a.add(b);
  EXPECT_LT(static_cast<double>(fabsl(static_cast<long double>(a.value()) - exact)), 1e-12 * static_cast<double>(fabsl(exact) + 1.0L));
}

TEST(NormalEqSums, EveryEntryEqualsTheDoubleSumOfTheSameRows) {
  // Rows shaped like the superset's: a few O(1) entries, zeros, a tau ramp.
  Rng rng;
  NormalEq eq;
  eq.clear();
  // The double sums, and the sums of the terms' sizes (what a sum's rounding is relative to:
  // an off-diagonal sum of mixed signs can cancel to far less).
  static double tri[core::pipeline::kTriangle], b[core::pipeline::kSuper], yy;
  static double tri_size[core::pipeline::kTriangle], b_size[core::pipeline::kSuper];
  for (double& v : tri) v = 0.0;
  for (double& v : b) v = 0.0;
  for (double& v : tri_size) v = 0.0;
  for (double& v : b_size) v = 0.0;
  yy = 0.0;
  for (int k = 0; k < 1500; ++k) {
    float row[core::pipeline::kSuper];
    const float tau = -1.0f + 2.0f * static_cast<float>(k) / 1500.0f;
    for (int p = 0; p < core::pipeline::kSuper; ++p) row[p] = p % 4 == 3 ? 0.0f : rng.next(2.0f) * (p > 9 ? tau : 1.0f);
    const float y = rng.next(4.0f);
    eq.add(row, y);
    for (int p = 0; p < core::pipeline::kSuper; ++p) {
      b[p] += static_cast<double>(row[p]) * static_cast<double>(y);
      b_size[p] += fabs(static_cast<double>(row[p]) * static_cast<double>(y));
      for (int q = 0; q <= p; ++q) {
        tri[NormalEq::index(p, q)] += static_cast<double>(row[p]) * static_cast<double>(row[q]);
        tri_size[NormalEq::index(p, q)] += fabs(static_cast<double>(row[p]) * static_cast<double>(row[q]));
      }
    }
    yy += static_cast<double>(y) * static_cast<double>(y);
  }
  double worst = 0.0;
  for (int p = 0; p < core::pipeline::kSuper; ++p) {
    if (b_size[p] > 0.0) worst = std::max(worst, fabs(eq.rhs(p) - b[p]) / b_size[p]);
    for (int q = 0; q <= p; ++q) {
      const double ref = tri[NormalEq::index(p, q)], size = tri_size[NormalEq::index(p, q)];
      if (size > 0.0) worst = std::max(worst, fabs(eq.at(p, q) - ref) / size);
      EXPECT_EQ(eq.at(p, q), eq.at(q, p));
    }
  }
  // 1,500 additions of ~2^-48 each at most (and the double reference's own 2^-53 each).
  EXPECT_LT(worst, 2e-12) << "largest difference from the double sums, over the sum of the terms' sizes";
  EXPECT_NEAR(eq.yySum(), yy, 1e-11 * yy);
  EXPECT_EQ(eq.rows, 1500u);
}

}  // namespace
}  // namespace moladis
