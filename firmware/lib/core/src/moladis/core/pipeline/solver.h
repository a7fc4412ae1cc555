// The dense solvers of the reconstruction, in one place: the port of solver.py solve_scaled_spd
// (one scaled SPD solve; the strategies' ridges: clip_leverarm 1e-6, clip_constrained 1e-9,
// clip_smooth 1e-10), factored three ways for the device's memory (Cholesky, Gauss, Cholesky
// with 4 right-hand sides), and numpy.linalg.solve/slogdet on 3 x 3. Each scales its matrix to
// a unit diagonal and adds its caller's ridge. Double precision throughout (the sums they solve are
// accumulated in double, pipeline/memory.h).
#pragma once

namespace moladis {
namespace core {
namespace pipeline {

constexpr int kMaxUnknowns = 15;     // the largest lever-arm candidate (clipping.h)
constexpr int kMaxSpdSize = 24;      // the smooth refit's coefficients per axis (clip_smooth.h)

// solve_least_squares after its drift ridge: unit-diagonal scaling, `ridge` on the diagonal,
// Cholesky. `a` (p x p, symmetric) is overwritten; false if it is not positive definite.
bool solveScaledCholesky(double a[kMaxUnknowns][kMaxUnknowns], const double b[kMaxUnknowns], int p,
                         double ridge, double x[kMaxUnknowns]);

// clip_constrained's solve: unit-diagonal scaling, `ridge`, then Gaussian elimination with
// partial pivoting (numpy.linalg.solve). `a` and `b` are overwritten; false on a zero pivot.
bool solveScaledGauss(double a[kMaxUnknowns][kMaxUnknowns], double b[kMaxUnknowns], int p, double ridge,
                      double x[kMaxUnknowns]);

// clip_smooth's solve with 4 right-hand sides: unit-diagonal scaling, `ridge`, Cholesky (the
// matrix is a sum of squares plus the ridge). `tri` (packed lower triangle, m <= kMaxSpdSize) is
// overwritten; `rhs` becomes the solution.
void solveSpd4(double* tri, int m, double rhs[][4], double ridge);

// 3 x 3 Gaussian elimination with partial pivoting (numpy.linalg.solve / slogdet): x = a^-1 b,
// returns log |det a|. `a` and `b` are overwritten.
double solve3(double a[3][3], double b[3], double x[3]);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
