// The reconstruction's dense solvers (solver.h).
#include "moladis/core/pipeline/solver.h"

#include <math.h>

#include <algorithm>
#include <utility>

namespace moladis {
namespace core {
namespace pipeline {

bool solveScaledCholesky(double a[kMaxUnknowns][kMaxUnknowns], const double b[kMaxUnknowns], int p,
                         double ridge, double x[kMaxUnknowns]) {
  double scale[kMaxUnknowns];
  for (int i = 0; i < p; ++i) scale[i] = 1.0 / sqrt(std::max(a[i][i], 1e-300));
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) a[i][j] *= scale[i] * scale[j];
    a[i][i] += ridge;
  }
  for (int j = 0; j < p; ++j) {
    double d = a[j][j];
    for (int k = 0; k < j; ++k) d -= a[j][k] * a[j][k];
    if (!(d > 0.0)) return false;
    a[j][j] = sqrt(d);
    for (int i = j + 1; i < p; ++i) {
      double v = a[i][j];
      for (int k = 0; k < j; ++k) v -= a[i][k] * a[j][k];
      a[i][j] = v / a[j][j];
    }
  }
  double y[kMaxUnknowns];
  for (int i = 0; i < p; ++i) {
    double v = b[i] * scale[i];
    for (int k = 0; k < i; ++k) v -= a[i][k] * y[k];
    y[i] = v / a[i][i];
  }
  for (int i = p - 1; i >= 0; --i) {
    double v = y[i];
    for (int k = i + 1; k < p; ++k) v -= a[k][i] * x[k];
    x[i] = v / a[i][i];
  }
  for (int i = 0; i < p; ++i) x[i] *= scale[i];
  return true;
}

bool solveScaledGauss(double a[kMaxUnknowns][kMaxUnknowns], double b[kMaxUnknowns], int p, double ridge,
                      double x[kMaxUnknowns]) {
  double scale[kMaxUnknowns];
  for (int i = 0; i < p; ++i) scale[i] = 1.0 / sqrt(std::max(a[i][i], 1e-300));
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) a[i][j] *= scale[i] * scale[j];
    a[i][i] += ridge;
    b[i] *= scale[i];
  }
  for (int col = 0; col < p; ++col) {
    int pivot = col;
    for (int r = col + 1; r < p; ++r) {
      if (fabs(a[r][col]) > fabs(a[pivot][col])) pivot = r;
    }
    if (!(fabs(a[pivot][col]) > 0.0)) return false;
    if (pivot != col) {
      for (int j = 0; j < p; ++j) std::swap(a[col][j], a[pivot][j]);
      std::swap(b[col], b[pivot]);
    }
    for (int r = col + 1; r < p; ++r) {
      const double factor = a[r][col] / a[col][col];
      for (int j = col; j < p; ++j) a[r][j] -= factor * a[col][j];
      b[r] -= factor * b[col];
    }
  }
  for (int i = p - 1; i >= 0; --i) {
    double v = b[i];
    for (int j = i + 1; j < p; ++j) v -= a[i][j] * x[j];
    x[i] = v / a[i][i];
  }
  for (int i = 0; i < p; ++i) x[i] *= scale[i];
  return true;
}

void solveSpd4(double* tri, int m, double rhs[][4], double ridge) {
  double scale[kMaxSpdSize];
  for (int i = 0; i < m; ++i) scale[i] = 1.0 / sqrt(std::max(tri[i * (i + 1) / 2 + i], 1e-300));
  for (int i = 0; i < m; ++i) {
    double* row = tri + i * (i + 1) / 2;
    for (int j = 0; j <= i; ++j) row[j] *= scale[i] * scale[j];
    row[i] += ridge;
    for (int r = 0; r < 4; ++r) rhs[i][r] *= scale[i];
  }
  for (int j = 0; j < m; ++j) {
    double* rj = tri + j * (j + 1) / 2;
    double d = rj[j];
    for (int k = 0; k < j; ++k) d -= rj[k] * rj[k];
    rj[j] = sqrt(std::max(d, 1e-300));
    for (int i = j + 1; i < m; ++i) {
      double* ri = tri + i * (i + 1) / 2;
      double v = ri[j];
      for (int k = 0; k < j; ++k) v -= ri[k] * rj[k];
      ri[j] = v / rj[j];
    }
  }
  for (int r = 0; r < 4; ++r) {
    for (int i = 0; i < m; ++i) {
      const double* ri = tri + i * (i + 1) / 2;
      double v = rhs[i][r];
      for (int k = 0; k < i; ++k) v -= ri[k] * rhs[k][r];
      rhs[i][r] = v / ri[i];
    }
    for (int i = m - 1; i >= 0; --i) {
      double v = rhs[i][r];
      for (int k = i + 1; k < m; ++k) v -= tri[k * (k + 1) / 2 + i] * rhs[k][r];
      rhs[i][r] = v / tri[i * (i + 1) / 2 + i];
    }
  }
  for (int i = 0; i < m; ++i) {
    for (int r = 0; r < 4; ++r) rhs[i][r] *= scale[i];
  }
}

double solve3(double a[3][3], double b[3], double x[3]) {
  double det = 1.0;
  for (int col = 0; col < 3; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 3; ++r) {
      if (fabs(a[r][col]) > fabs(a[pivot][col])) pivot = r;
    }
    if (pivot != col) {
      for (int j = 0; j < 3; ++j) std::swap(a[col][j], a[pivot][j]);
      std::swap(b[col], b[pivot]);
    }
    det *= a[col][col];
    for (int r = col + 1; r < 3; ++r) {
      const double factor = a[r][col] / a[col][col];
      for (int j = col; j < 3; ++j) a[r][j] -= factor * a[col][j];
      b[r] -= factor * b[col];
    }
  }
  for (int i = 2; i >= 0; --i) {
    double v = b[i];
    for (int j = i + 1; j < 3; ++j) v -= a[i][j] * x[j];
    x[i] = v / a[i][i];
  }
  return log(fabs(det));
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
