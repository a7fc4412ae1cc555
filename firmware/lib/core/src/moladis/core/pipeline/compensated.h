// A running sum of float products kept as two floats, hi + lo (a "double-float"), for the
// reconstruction's normal equations. The Cortex-M4F has a single-precision FPU only: each double
// multiply-add there is two library calls (~150 instructions with the conversions), and the
// lever-arm fits make ~150 of them a row over ~1,500 rows a pass. Here a product of two floats is
// exact (fmaf gives its rounding error) and each addition keeps its rounding error in `lo`
// (Knuth's two-sum, then renormalised): each addition loses about 2^-48 of the sum (a double
// 2^-53), far below what the solves' unit-diagonal scaling and ridges leave
// (1e-6, 1e-9 of the diagonal), in ~10 FPU instructions a term. Same size as the double it
// replaces (8 B), so every buffer that holds sums (pipeline/memory.h) keeps its size.
#pragma once

#include <math.h>

namespace moladis {
namespace core {
namespace pipeline {

struct CompensatedSum {
  float hi;
  float lo;

  // hi + lo += a * b. The product's own error comes from fmaf (one VFMA on the M4F), so `p` has
  // uses that GCC cannot contract into a fused multiply-add: the error-free transforms stay exact.
  // Inline even at -Os: a call costs as much as the arithmetic.
  __attribute__((always_inline)) void addProduct(float a, float b) {
    const float p = a * b;
    const float p_err = fmaf(a, b, -p);
    add(p, p_err);
  }
  __attribute__((always_inline)) void add(float v, float v_err) {
    const float s = hi + v;
    const float bv = s - hi;
    const float err = (hi - (s - bv)) + (lo + ((v - bv) + v_err));
    // Renormalised (fast two-sum: |s| >= |err|), so lo stays within half an ulp of hi and the
    // pair never loses more than ~2^-48 of the sum an addition.
    hi = s + err;
    lo = err - (hi - s);
  }
  void add(const CompensatedSum& other) {
    add(other.hi, other.lo);
  }
  double value() const { return static_cast<double>(hi) + static_cast<double>(lo); }
};

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
