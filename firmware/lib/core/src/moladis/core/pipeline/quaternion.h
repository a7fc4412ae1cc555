// quaternion.py: unit quaternions (w, x, y, z), body -> earth, and the 3-vector helpers every
// stage uses. Inline: they run for every sample of every pass.
#pragma once

#include <math.h>

namespace moladis {
namespace core {
namespace pipeline {

struct Quat {
  float w, x, y, z;
};

constexpr Quat kIdentity = {1.0f, 0.0f, 0.0f, 0.0f};

inline Quat qMul(const Quat& p, const Quat& q) {
  return Quat{p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z,
              p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
              p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x,
              p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w};
}

// Row-major body -> earth rotation matrix (to_matrix).
inline void qMatrix(const Quat& q, float m[9]) {
  const float w = q.w, x = q.x, y = q.y, z = q.z;
  m[0] = 1.0f - 2.0f * (y * y + z * z);
  m[1] = 2.0f * (x * y - w * z);
  m[2] = 2.0f * (x * z + w * y);
  m[3] = 2.0f * (x * y + w * z);
  m[4] = 1.0f - 2.0f * (x * x + z * z);
  m[5] = 2.0f * (y * z - w * x);
  m[6] = 2.0f * (x * z - w * y);
  m[7] = 2.0f * (y * z + w * x);
  m[8] = 1.0f - 2.0f * (x * x + y * y);
}

inline void qRotate(const Quat& q, const float v[3], float out[3]) {
  float m[9];
  qMatrix(q, m);
  for (int r = 0; r < 3; ++r) out[r] = m[r * 3] * v[0] + m[r * 3 + 1] * v[1] + m[r * 3 + 2] * v[2];
}

inline Quat qFromRotationVector(const float rv[3]) {
  const float angle = sqrtf(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2]);
  const float half = 0.5f * angle;
  const float scale = angle > 1e-12f ? sinf(half) / angle : 0.5f;
  return Quat{cosf(half), rv[0] * scale, rv[1] * scale, rv[2] * scale};
}

inline void cross(const float a[3], const float b[3], float out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

inline float norm3(const float v[3]) { return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// from_two_vectors: shortest rotation taking direction a onto direction b.
inline Quat qFromTwoVectors(const float a_in[3], const float b_in[3]) {
  float a[3], b[3];
  const float na = norm3(a_in), nb = norm3(b_in);
  for (int i = 0; i < 3; ++i) {
    a[i] = a_in[i] / na;
    b[i] = b_in[i] / nb;
  }
  float axis[3];
  cross(a, b, axis);
  const float s = norm3(axis);
  const float c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  if (s < 1e-12f) {
    if (c > 0.0f) return kIdentity;
    const float x_axis[3] = {1.0f, 0.0f, 0.0f};
    const float y_axis[3] = {0.0f, 1.0f, 0.0f};
    float ortho[3];
    cross(a, x_axis, ortho);
    if (norm3(ortho) < 1e-6f) cross(a, y_axis, ortho);
    const float no = norm3(ortho);
    return Quat{0.0f, ortho[0] / no, ortho[1] / no, ortho[2] / no};
  }
  const float angle = atan2f(s, c);
  const float rv[3] = {axis[0] / s * angle, axis[1] / s * angle, axis[2] / s * angle};
  return qFromRotationVector(rv);
}

inline Quat qAboutZ(float angle_rad) { return Quat{cosf(angle_rad / 2.0f), 0.0f, 0.0f, sinf(angle_rad / 2.0f)}; }

// Body -> earth: R(q) v.
inline void earth(const Quat& q, const float body[3], float out[3]) {
  float m[9];
  qMatrix(q, m);
  for (int r = 0; r < 3; ++r) out[r] = m[r * 3] * body[0] + m[r * 3 + 1] * body[1] + m[r * 3 + 2] * body[2];
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
