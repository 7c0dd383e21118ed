// Small rotation helpers shared by the controller and the experts (sim-internal).
#pragma once

#include <array>
#include <cmath>

#include "lotus/sim/world.h"

namespace lotus::sim {

using Mat3 = std::array<double, 9>;  // row-major

inline constexpr double kPi = 3.14159265358979323846;

// R = Rz(yaw) Ry(pitch) Rx(roll): the gripper's joint chain.
inline Mat3 euler_zyx_to_mat(double yaw, double pitch, double roll) {
  double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch), cr = std::cos(roll),
         sr = std::sin(roll);
  return {cy * cp,
          cy * sp * sr - sy * cr,
          cy * sp * cr + sy * sr,
          sy * cp,
          sy * sp * sr + cy * cr,
          sy * sp * cr - cy * sr,
          -sp,
          cp * sr,
          cp * cr};
}

// Inverse of euler_zyx_to_mat; yaw is unwrapped to the branch nearest `yaw_hint`.
inline Vec3 mat_to_euler_zyx(const Mat3& R, double yaw_hint) {
  double pitch = std::asin(std::fmax(-1.0, std::fmin(1.0, -R[6])));
  double yaw = std::atan2(R[3], R[0]);
  double roll = std::atan2(R[7], R[8]);
  while (yaw - yaw_hint > kPi) yaw -= 2 * kPi;
  while (yaw - yaw_hint < -kPi) yaw += 2 * kPi;
  return {yaw, pitch, roll};
}

inline Mat3 mat_mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  return c;
}

inline Mat3 mat_transpose(const Mat3& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }

// Rotation matrix of an axis-angle vector (Rodrigues).
inline Mat3 axis_angle_to_mat(const Vec3& w) {
  double th = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (th < 1e-12) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double x = w[0] / th, y = w[1] / th, z = w[2] / th, c = std::cos(th), s = std::sin(th), t = 1 - c;
  return {t * x * x + c,     t * x * y - s * z, t * x * z + s * y, t * x * y + s * z, t * y * y + c,
          t * y * z - s * x, t * x * z - s * y, t * y * z + s * x, t * z * z + c};
}

// Axis-angle vector of a rotation matrix (angle in [0, pi]).
inline Vec3 mat_to_axis_angle(const Mat3& R) {
  double c = std::fmax(-1.0, std::fmin(1.0, (R[0] + R[4] + R[8] - 1) / 2));
  double th = std::acos(c);
  Vec3 v{R[7] - R[5], R[2] - R[6], R[3] - R[1]};
  double s = std::sin(th);
  if (th < 1e-9) return {v[0] / 2, v[1] / 2, v[2] / 2};
  if (s < 1e-6) {
    // near pi: axis from the diagonal
    double x = std::sqrt(std::fmax(0.0, (R[0] + 1) / 2)), y = std::sqrt(std::fmax(0.0, (R[4] + 1) / 2)),
           z = std::sqrt(std::fmax(0.0, (R[8] + 1) / 2));
    if (R[1] < 0) y = -y;
    if (R[2] < 0) z = -z;
    return {x * th, y * th, z * th};
  }
  double k = th / (2 * s);
  return {v[0] * k, v[1] * k, v[2] * k};
}

// robosuite's quat2axisangle for a quaternion (x, y, z, w).
inline Vec3 quat_xyzw_to_axis_angle(const std::array<double, 4>& q) {
  double w = std::fmax(-1.0, std::fmin(1.0, q[3]));
  double den = std::sqrt(1.0 - w * w);
  if (den < 1e-12) return {0, 0, 0};
  double angle = 2.0 * std::acos(w);
  return {q[0] * angle / den, q[1] * angle / den, q[2] * angle / den};
}

inline double wrap_angle(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace lotus::sim
