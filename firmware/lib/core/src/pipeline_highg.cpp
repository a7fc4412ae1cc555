// kinematics/highg.py: fuse, align, noise_half_width_mps, scale_doubt_mps; frames/highg.py's
// highg_on_imu_times (the add-on on the IMU's times).
#include "moladis/core/pipeline/highg.h"

#include <math.h>
#include <string.h>

#include <algorithm>

#include "moladis/core/pipeline/solver.h"
#include "moladis/core/pipeline/stationary.h"

namespace moladis {
namespace core {
namespace pipeline {

namespace {

constexpr uint32_t kClipGuard = 2;            // CLIP_GUARD
constexpr uint32_t kMinPairs = 50;            // MIN_PAIRS
constexpr double kMisalignedNoiseRatio = 1.5;  // MISALIGNED_NOISE_RATIO
constexpr uint32_t kResidualChunks = 4;       // RESIDUAL_CHUNKS
constexpr double kMisalignedFloorG = 0.15;    // MISALIGNED_FLOOR_G
constexpr float kScaleSigma = 0.005f;         // SCALE_SIGMA
constexpr float kScaleZ = 2.0f;               // SCALE_Z
constexpr float kNearRange = 0.95f;           // NEAR_RANGE
constexpr int kAlignRounds = 8;               // ALIGN_ROUNDS
constexpr double kRotationStartDeg = 15.0;    // ROTATION_START_DEG
constexpr double kImuLsbG = 1e-3;             // HighgSettings.imu_lsb_g
constexpr double kHighgLsbG = 0.049;          // HighgSettings.highg_lsb_g
constexpr float kNoiseZ = 2.0f;               // interval.NOISE_Z
constexpr double kG0d = 9.80665;

// Sums over the usable rows: everything align()'s least squares and Kabsch steps read.
struct HighgSums {
  double n;
  double r[3][3];         // sum R_k (R_k = rigid / g0, per metre of lever arm)
  double rtr[3][3];       // sum R_k^T R_k
  double imu[3], h[3];    // sum imu_k, sum h_k
  double rt_imu[3];       // sum R_k^T imu_k
  double s[3][3][3];      // s[i][p][j] = sum R_k[i][p] h_k[j]
  double imu_h[3][3];     // sum imu_k h_k^T
};

// Mean over axes of each axis's (population) standard deviation: highg.still_sigma.
struct StillStats {
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  uint32_t n = 0;
  void add(const float v[3]) {
    for (int a = 0; a < 3; ++a) {
      const double x = static_cast<double>(v[a]);
      sum[a] += x;
      sq[a] += x * x;
    }
    ++n;
  }
  double sigma(double floor_g) const {
    if (n < 3) return floor_g;
    double mean_std = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double m = sum[a] / n;
      mean_std += sqrt(std::max(0.0, sq[a] / n - m * m)) / 3.0;
    }
    return std::max(floor_g, mean_std);
  }
};

// The IMU clipped on `axis` within kClipGuard samples of k (highg._dilate).
bool taken(const PipelineScratch& s, uint32_t n, uint32_t k, int axis) {
  const uint32_t lo = k >= kClipGuard ? k - kClipGuard : 0;
  const uint32_t hi = std::min(n - 1, k + kClipGuard);
  for (uint32_t i = lo; i <= hi; ++i) {
    if (bitGet(s.clipped[axis], i)) return true;
  }
  return false;
}
bool takenAny(const PipelineScratch& s, uint32_t n, uint32_t k) {
  return taken(s, n, k, 0) || taken(s, n, k, 1) || taken(s, n, k, 2);
}

// highg.rigid_body_matrices / g0 at k: [w]x^2 + [w']x, w' as numpy.gradient along the sample times
// (second order inside, one-sided at the ends).
void rigidAt(const Capture& c, uint32_t k, double m[3][3]) {
  const uint32_t n = c.n();
  double w[3], lo[3], hi[3];
  auto rate = [&](uint32_t i, double out[3]) {
    float f[3];
    c.gyroRps(i, f);
    for (int a = 0; a < 3; ++a) out[a] = static_cast<double>(f[a]);
  };
  rate(k, w);
  double dw[3];
  if (k == 0 || k + 1 >= n) {
    const uint32_t a = k == 0 ? 0 : k - 1, b = k == 0 ? 1 : k;
    rate(a, lo);
    rate(b, hi);
    const double h = c.dtUsRaw(b) * 1e-6;
    for (int i = 0; i < 3; ++i) dw[i] = h > 0 ? (hi[i] - lo[i]) / h : 0.0;
  } else {
    rate(k - 1, lo);
    rate(k + 1, hi);
    const double hs = c.dtUsRaw(k) * 1e-6, hd = c.dtUsRaw(k + 1) * 1e-6;
    const double den = hs * hd * (hd + hs);
    for (int i = 0; i < 3; ++i) {
      dw[i] = den > 0 ? (hs * hs * hi[i] + (hd * hd - hs * hs) * w[i] - hd * hd * lo[i]) / den : 0.0;
    }
  }
  const double w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  const double skew[3][3] = {{0, -dw[2], dw[1]}, {dw[2], 0, -dw[0]}, {-dw[1], dw[0], 0}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      m[i][j] = (w[i] * w[j] - (i == j ? w2 : 0.0) + skew[i][j]) / kG0d;
    }
  }
}

// The aligned add-on as the IMU would read it: A h + c - R r.
void applyAlignment(const HighgFit& f, const float h[3], const double rig[3][3], float out[3]) {
  for (int i = 0; i < 3; ++i) {
    double v = static_cast<double>(f.offset_g[i]);
    for (int j = 0; j < 3; ++j) {
      v += static_cast<double>(f.matrix[i * 3 + j]) * static_cast<double>(h[j]) -
           rig[i][j] * static_cast<double>(f.lever_m[j]);
    }
    out[i] = static_cast<float>(v);
  }
}

// Cyclic Jacobi on a symmetric 3 x 3: a's eigenvalues in d, eigenvectors the columns of v.
void jacobiEigen3(double a[3][3], double v[3][3], double d[3]) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) v[i][j] = i == j ? 1.0 : 0.0;
  }
  for (int sweep = 0; sweep < 30; ++sweep) {
    const double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
    if (off < 1e-300) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (fabs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
        const double cs = 1.0 / sqrt(t * t + 1.0), sn = t * cs;
        for (int k = 0; k < 3; ++k) {  // a <- J^T a J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = cs * akp - sn * akq;
          a[k][q] = sn * akp + cs * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = cs * apk - sn * aqk;
          a[q][k] = sn * apk + cs * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = cs * vkp - sn * vkq;
          v[k][q] = sn * vkp + cs * vkq;
        }
      }
    }
  }
  for (int i = 0; i < 3; ++i) d[i] = a[i][i];
}

// Kabsch: the rotation nearest b (u diag(1, 1, det(u v^T)) v^T of b's SVD). b^T b's eigenvectors
// are v; u_i = b v_i / sigma_i for the two largest, u_3 = u_1 x u_2 (no division by a small
// sigma), and then R = u1 v1^T + u2 v2^T + det(v) u3 v3^T.
void kabsch(const double b[3][3], double r[3][3]) {
  double btb[3][3], v[3][3], d[3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      btb[i][j] = 0.0;
      for (int k = 0; k < 3; ++k) btb[i][j] += b[k][i] * b[k][j];
    }
  }
  jacobiEigen3(btb, v, d);
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int x, int y) { return d[x] > d[y]; });
  double vs[3][3], u[3][3];
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 3; ++i) vs[i][c] = v[i][order[c]];
  }
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < 3; ++i) {
      u[i][c] = 0.0;
      for (int k = 0; k < 3; ++k) u[i][c] += b[i][k] * vs[k][c];
    }
    if (c == 1) {  // Gram-Schmidt against u1: the two are orthogonal in exact arithmetic
      double dot = 0.0;
      for (int i = 0; i < 3; ++i) dot += u[i][0] * u[i][1];
      for (int i = 0; i < 3; ++i) u[i][1] -= dot * u[i][0];
    }
    double norm = 0.0;
    for (int i = 0; i < 3; ++i) norm += u[i][c] * u[i][c];
    norm = sqrt(norm);
    for (int i = 0; i < 3; ++i) u[i][c] = norm > 0 ? u[i][c] / norm : (i == c ? 1.0 : 0.0);
  }
  u[0][2] = u[1][0] * u[2][1] - u[2][0] * u[1][1];
  u[1][2] = u[2][0] * u[0][1] - u[0][0] * u[2][1];
  u[2][2] = u[0][0] * u[1][1] - u[1][0] * u[0][1];
  const double det_v = vs[0][0] * (vs[1][1] * vs[2][2] - vs[1][2] * vs[2][1]) -
                       vs[0][1] * (vs[1][0] * vs[2][2] - vs[1][2] * vs[2][0]) +
                       vs[0][2] * (vs[1][0] * vs[2][1] - vs[1][1] * vs[2][0]);
  const double sign[3] = {1.0, 1.0, det_v >= 0 ? 1.0 : -1.0};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r[i][j] = 0.0;
      for (int c = 0; c < 3; ++c) r[i][j] += sign[c] * u[i][c] * vs[j][c];
    }
  }
}

// highg.align's alternation on the sums: given A, (c, r) by least squares; given (c, r), A by
// Kabsch between h and imu - c + R r. Returns false when the 6 x 6 system is singular.
bool alignFromSums(const HighgSums& s, HighgFit* f) {
  // The start: the configured mounting (identity: the header's rotation is applied already)
  // unless the data's rotation, Kabsch of the centred pairs, is further from it than 15 degrees.
  double a[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double centred[3][3], start[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) centred[i][j] = s.imu_h[i][j] - s.imu[i] * s.h[j] / s.n;
  }
  kabsch(centred, start);
  const double cos_start = std::min(1.0, std::max(-1.0, (start[0][0] + start[1][1] + start[2][2] - 1.0) / 2.0));
  if (acos(cos_start) * 57.29577951308232 > kRotationStartDeg) memcpy(a, start, sizeof a);
  double theta[kMaxUnknowns] = {};
  for (int round = 0; round < kAlignRounds; ++round) {
    double normal[kMaxUnknowns][kMaxUnknowns] = {}, rhs[kMaxUnknowns] = {};
    for (int i = 0; i < 3; ++i) {
      normal[i][i] = s.n;
      for (int p = 0; p < 3; ++p) {
        normal[i][3 + p] = normal[3 + p][i] = -s.r[i][p];
        normal[3 + i][3 + p] = s.rtr[i][p];
      }
    }
    for (int i = 0; i < 3; ++i) {
      rhs[i] = s.imu[i];
      for (int j = 0; j < 3; ++j) rhs[i] -= a[i][j] * s.h[j];
    }
    for (int p = 0; p < 3; ++p) {
      rhs[3 + p] = -s.rt_imu[p];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) rhs[3 + p] += a[i][j] * s.s[i][p][j];
      }
    }
    if (!solveScaledGauss(normal, rhs, 6, 0.0, theta)) return false;
    double b[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        b[i][j] = s.imu_h[i][j] - theta[i] * s.h[j];
        for (int p = 0; p < 3; ++p) b[i][j] += theta[3 + p] * s.s[i][p][j];
      }
    }
    kabsch(b, a);
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) f->matrix[i * 3 + j] = static_cast<float>(a[i][j]);
    f->offset_g[i] = static_cast<float>(theta[i]);
    f->lever_m[i] = static_cast<float>(theta[3 + i]);
  }
  return true;
}

}  // namespace

HighgOnImu::HighgOnImu(const CaptureSlot& slot) : slot_(slot) {
  const frame_spec::SessionHeader& h = slot.header;
  if (!h.hasHighG() || h.highg.odr_mhz == 0 || h.highg.per_frame == 0) return;
  count_ = h.highg.sample_count;
  per_frame_ = h.highg.per_frame;
  period_us_ = 1e9 / h.highg.odr_mhz;
  scale_g_ = h.highg.scale_ng * 1e-9;
  for (int i = 0; i < 9; ++i) rotation_[i] = h.highg.rotation_ppm[i] * 1e-6;
}

double HighgOnImu::timeUs(uint32_t j) const {
  int32_t first = 0;
  slot_.highGFrameTime(j / per_frame_, &first);
  return first + (j % per_frame_) * period_us_;
}

void HighgOnImu::countsAt(uint32_t j, double out[3]) const {
  frame_spec::HighGSample s = {};
  slot_.highGSample(j, &s);
  for (int a = 0; a < 3; ++a) out[a] = s.accel[a];
}

bool HighgOnImu::at(double t_us, float out_g[3]) {
  if (count_ == 0) return false;
  const double first = timeUs(0), last = timeUs(count_ - 1);
  if (t_us < first - period_us_ || t_us > last + period_us_) return false;
  double counts[3];
  if (t_us <= first) {
    countsAt(0, counts);
  } else if (t_us >= last) {
    countsAt(count_ - 1, counts);
  } else {
    if (j_ >= count_ || timeUs(j_) > t_us) j_ = 0;
    while (j_ + 2 < count_ && timeUs(j_ + 1) <= t_us) ++j_;
    double lo[3], hi[3];
    countsAt(j_, lo);
    countsAt(j_ + 1, hi);
    const double t0 = timeUs(j_), t1 = timeUs(j_ + 1);
    const double f = t1 > t0 ? (t_us - t0) / (t1 - t0) : 0.0;
    for (int a = 0; a < 3; ++a) counts[a] = lo[a] + f * (hi[a] - lo[a]);
  }
  for (int i = 0; i < 3; ++i) {
    double v = 0.0;
    for (int j = 0; j < 3; ++j) v += rotation_[i * 3 + j] * counts[j] * scale_g_;
    out_g[i] = static_cast<float>(v);
  }
  return true;
}

void fuseHighg(Capture& c, const CaptureSlot& slot, uint32_t first_end, HighgFit* out) {
  memset(out, 0, sizeof *out);
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  HighgOnImu addon(slot);
  if (addon.count() == 0 || n < 3) return;
  const float near_g = kNearRange * static_cast<float>(slot.header.highg.range_g);
  first_end = std::min(first_end, n);

  // Pass 1: the checks, the opening still's noise of both parts, the alignment's sums.
  HighgSums sums;
  memset(&sums, 0, sizeof sums);
  StillStats imu_still, highg_still;
  double t_us = 0.0;
  for (uint32_t k = 0; k < n; ++k) {
    if (k > 0) t_us += c.dtUsRaw(k);
    float h[3];
    const bool covered = addon.at(t_us, h);
    const float* imu_f = s.vec[k];
    const double imu[3] = {imu_f[0], imu_f[1], imu_f[2]}, hd[3] = {h[0], h[1], h[2]};
    if (k < first_end) imu_still.add(imu_f);
    if (k < first_end && covered) highg_still.add(h);
    const bool highg_clipped = covered && (fabsf(h[0]) >= near_g || fabsf(h[1]) >= near_g || fabsf(h[2]) >= near_g);
    if (highg_clipped && anyClipped(s, k)) return;  // beyond the add-on's range too
    const bool took = takenAny(s, n, k);
    if (took && !covered) return;  // the window missed a clipped sample: nothing measured it
    if (took || highg_clipped || !covered) continue;
    double r[3][3];
    rigidAt(c, k, r);
    sums.n += 1.0;
    for (int i = 0; i < 3; ++i) {
      sums.imu[i] += imu[i];
      sums.h[i] += hd[i];
      for (int p = 0; p < 3; ++p) {
        sums.r[i][p] += r[i][p];
        sums.rt_imu[p] += r[i][p] * imu[i];
        sums.imu_h[i][p] += imu[i] * hd[p];
        for (int q = 0; q < 3; ++q) {
          sums.rtr[p][q] += r[i][p] * r[i][q];
          sums.s[i][p][q] += r[i][p] * hd[q];
        }
      }
    }
  }
  const double sigma_imu = imu_still.sigma(kImuLsbG / sqrt(12.0));
  const double raw_sigma_h = highg_still.sigma(kHighgLsbG / sqrt(12.0));
  out->pairs = static_cast<uint32_t>(sums.n);
  if (out->pairs < kMinPairs || !alignFromSums(sums, out)) return;
  out->aligned = true;

  // Pass 2: the residual, overall and in 4 consecutive chunks of the usable rows (a mounting
  // that moved shows in the part after the move); then the aligned add-on's still noise.
  const uint32_t base = out->pairs / kResidualChunks, extra = out->pairs % kResidualChunks;
  double total = 0.0, chunk = 0.0, worst = 0.0;
  uint32_t used = 0, in_chunk = 0, chunk_index = 0;
  StillStats aligned_still;
  addon.reset();
  t_us = 0.0;
  for (uint32_t k = 0; k < n; ++k) {
    if (k > 0) t_us += c.dtUsRaw(k);
    float h[3];
    const bool covered = addon.at(t_us, h);
    if (!covered) continue;
    double r[3][3];
    rigidAt(c, k, r);
    float hi[3];
    applyAlignment(*out, h, r, hi);
    if (k < first_end) aligned_still.add(hi);
    const bool highg_clipped = fabsf(h[0]) >= near_g || fabsf(h[1]) >= near_g || fabsf(h[2]) >= near_g;
    if (highg_clipped || takenAny(s, n, k)) continue;
    double row = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double d = static_cast<double>(s.vec[k][a]) - static_cast<double>(hi[a]);
      row += d * d / 3.0;
    }
    total += row;
    chunk += row;
    ++used;
    if (++in_chunk == base + (chunk_index < extra ? 1 : 0)) {
      worst = std::max(worst, sqrt(chunk / in_chunk));
      chunk = 0.0;
      in_chunk = 0;
      ++chunk_index;
    }
  }
  out->residual_g = static_cast<float>(sqrt(total / std::max<uint32_t>(used, 1)));
  const double trace = out->matrix[0] + out->matrix[4] + out->matrix[8];
  out->rotation_deg = static_cast<float>(acos(std::min(1.0, std::max(-1.0, (trace - 1.0) / 2.0))) * 57.29577951308232);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double m = 0.0;
      for (int k = 0; k < 3; ++k) {
        m += static_cast<double>(out->matrix[i * 3 + k]) * slot.header.highg.rotation_ppm[k * 3 + j] * 1e-6;
      }
      out->mounting[i * 3 + j] = static_cast<float>(m);
    }
  }
  out->misaligned = worst > std::max(kMisalignedFloorG, kMisalignedNoiseRatio * hypot(sigma_imu, raw_sigma_h));
  if (out->misaligned) return;

  // Pass 3: the fused force, in place; the noise of what was fused over the motion.
  const double sigma_h = aligned_still.sigma(kHighgLsbG / sqrt(12.0));
  const float w_imu = static_cast<float>(sigma_h * sigma_h / (sigma_h * sigma_h + sigma_imu * sigma_imu));
  const double sigma_blend = sigma_imu * sigma_h / hypot(sigma_imu, sigma_h);
  double var = 0.0;
  uint32_t taken_moving = 0;
  addon.reset();
  t_us = 0.0;
  for (uint32_t k = 0; k < n; ++k) {
    if (k > 0) t_us += c.dtUsRaw(k);
    float h[3];
    const bool covered = addon.at(t_us, h);
    const bool moving = !bitGet(s.still, k);
    bool any = false;
    double row_var = 0.0;
    if (covered) {
      double r[3][3];
      rigidAt(c, k, r);
      float hi[3];
      applyAlignment(*out, h, r, hi);
      for (int a = 0; a < 3; ++a) {
        if (taken(s, n, k, a)) {
          s.vec[k][a] = hi[a];
          row_var += sigma_h * sigma_h / 3.0;
          any = true;
        } else {
          s.vec[k][a] = w_imu * s.vec[k][a] + (1.0f - w_imu) * hi[a];
          row_var += sigma_blend * sigma_blend / 3.0;
        }
      }
    } else {
      row_var = sigma_imu * sigma_imu;
    }
    if (moving) {
      var += row_var;
      if (any) ++taken_moving;
    }
  }
  out->fused = true;
  out->sigma_imu_g = static_cast<float>(sigma_imu);
  out->sigma_highg_g = static_cast<float>(sigma_h);
  const double noise_only = sigma_imu * sigma_imu + sigma_h * sigma_h;
  const double residual = out->residual_g;
  const double systematic_g = sqrt(std::max(0.0, residual * residual - noise_only));
  const double period_s = static_cast<double>(c.period_s);
  out->noise_mps = static_cast<float>(static_cast<double>(kNoiseZ) * kG0d * period_s * sqrt(var) +
                                      kG0d * systematic_g * taken_moving * period_s);
}

void highgScaleDoubt(Capture& c, const CaptureSlot& slot, const HighgFit& fit, OrientationTrack& track, float peak,
                     float* down_mps, float* up_mps) {
  *down_mps = *up_mps = 0.0f;
  PipelineScratch& s = c.s();
  const uint32_t n = c.n();
  HighgOnImu addon(slot);
  // The peak speed with each axis's scale moved by -/+ SCALE_SIGMA where the add-on alone
  // measured it, [axis][-, +], over the runs holding such samples; every other row keeps its
  // speed (`outside`).
  float peaks[3][2] = {};
  bool moved[3] = {false, false, false};
  float outside = 0.0f;
  // One row's change of the earth-frame force for each axis's scale (m/s^2), at the track's sample.
  auto change = [&](uint32_t i, double t_us, float e[3][3]) {
    for (int x = 0; x < 3; ++x) e[x][0] = e[x][1] = e[x][2] = 0.0f;
    float h[3];
    if (!takenAny(s, n, i) || !addon.at(t_us, h)) return;
    double r[3][3];
    rigidAt(c, i, r);
    float hi[3];
    applyAlignment(fit, h, r, hi);
    const Quat q = track.smoothed();
    for (int x = 0; x < 3; ++x) {
      if (!taken(s, n, i, x)) continue;
      float body[3] = {0.0f, 0.0f, 0.0f};
      body[x] = hi[x] * kScaleSigma;
      earth(q, body, e[x]);
      for (int y = 0; y < 3; ++y) e[x][y] *= kG0;
      moved[x] = true;
    }
  };
  uint32_t k = 0;
  while (k < n) {
    uint32_t a, b;
    if (!motionRun(s, n, k, &a, &b)) {
      outside = std::max(outside, norm3(s.vec[k]));
      ++k;
      continue;
    }
    k = b + 1;
    bool any = false;
    for (uint32_t i = a; i <= b && !any; ++i) any = takenAny(s, n, i);
    if (!any) {
      for (uint32_t i = a; i <= b; ++i) outside = std::max(outside, norm3(s.vec[i]));
      continue;
    }
    // zupt_velocity of the change: from zero at the still sample before the run, its left-over
    // at the still sample after removed linearly in time (none when the run ends the capture).
    const uint32_t anchor = a == 0 ? 0 : a - 1;
    const uint32_t stop = b + 1 < n ? b + 1 : n - 1;
    const bool drift = b + 1 < n;
    double t_anchor = 0.0, span_us = 0.0;
    for (uint32_t i = 1; i <= anchor; ++i) t_anchor += c.dtUsRaw(i);
    for (uint32_t i = anchor + 1; i <= stop; ++i) span_us += c.dtUsRaw(i);
    float total[3][3] = {};
    for (int pass = 0; pass < 2; ++pass) {
      addon.reset();
      track.seek(anchor);
      double t_us = t_anchor;
      float prev[3][3], e[3][3], v[3][3] = {};
      change(anchor, t_us, prev);
      for (uint32_t i = anchor + 1; i <= stop; ++i) {
        track.advance();
        t_us += c.dtUsRaw(i);
        change(i, t_us, e);
        const float h_s = 0.5f * static_cast<float>(c.dtUsRaw(i)) * 1e-6f;
        for (int x = 0; x < 3; ++x) {
          for (int y = 0; y < 3; ++y) {
            v[x][y] += (e[x][y] + prev[x][y]) * h_s;
            prev[x][y] = e[x][y];
          }
        }
        if (pass == 0) continue;
        const bool zero = bitGet(s.still, i) || (drift && i == stop);
        const float f = drift && span_us > 0 ? static_cast<float>((t_us - t_anchor) / span_us) : 0.0f;
        for (int x = 0; x < 3; ++x) {
          float minus[3], plus[3];
          for (int y = 0; y < 3; ++y) {
            const float dv = zero ? 0.0f : v[x][y] - f * total[x][y];
            minus[y] = s.vec[i][y] - dv;
            plus[y] = s.vec[i][y] + dv;
          }
          peaks[x][0] = std::max(peaks[x][0], norm3(minus));
          peaks[x][1] = std::max(peaks[x][1], norm3(plus));
        }
      }
      if (pass == 0) memcpy(total, v, sizeof total);
    }
  }
  double down2 = 0.0, up2 = 0.0;
  for (int x = 0; x < 3; ++x) {
    if (!moved[x]) continue;
    const double lo = static_cast<double>(std::max(outside, std::min(peaks[x][0], peaks[x][1])));
    const double hi = static_cast<double>(std::max(outside, std::max(peaks[x][0], peaks[x][1])));
    const double below = std::max(0.0, static_cast<double>(peak) - lo), above = std::max(0.0, hi - static_cast<double>(peak));
    down2 += below * below;
    up2 += above * above;
  }
  *down_mps = kScaleZ * static_cast<float>(sqrt(down2));
  *up_mps = kScaleZ * static_cast<float>(sqrt(up2));
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
