#include "calibration/attitude.hpp"

#include <cmath>

namespace calstand::calibration {

Eigen::Matrix3d dcm_from_quaternion(const Quaternion& q) {
  const double a = q.a, b = q.b, c = q.c, d = q.d;
  Eigen::Matrix3d A;
  A << a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c),  //
      2 * (b * c - a * d), a * a - b * b + c * c - d * d, 2 * (c * d + a * b),   //
      2 * (b * d + a * c), 2 * (c * d - a * b), a * a - b * b - c * c + d * d;
  return A;
}

Quaternion quaternion_from_dcm(const Eigen::Matrix3d& A) {
  // From the paper's A: A(1,2) − A(2,1) = 4ab, A(2,0) − A(0,2) = 4ac, A(0,1) − A(1,0) = 4ad,
  // and the diagonal gives 4a², 4b², 4c², 4d². Shepperd: divide by the largest of them.
  const double tr = A.trace();
  const double w[4] = {1.0 + tr, 1.0 + 2 * A(0, 0) - tr, 1.0 + 2 * A(1, 1) - tr,
                       1.0 + 2 * A(2, 2) - tr};  // = 4a², 4b², 4c², 4d²
  int k = 0;
  for (int i = 1; i < 4; ++i)
    if (w[i] > w[k]) k = i;
  const double s = 2.0 * std::sqrt(w[k]);  // = 4·|component k|
  Quaternion q;
  switch (k) {
    case 0:
      q = {s / 4, (A(1, 2) - A(2, 1)) / s, (A(2, 0) - A(0, 2)) / s, (A(0, 1) - A(1, 0)) / s};
      break;
    case 1:
      q = {(A(1, 2) - A(2, 1)) / s, s / 4, (A(0, 1) + A(1, 0)) / s, (A(0, 2) + A(2, 0)) / s};
      break;
    case 2:
      q = {(A(2, 0) - A(0, 2)) / s, (A(0, 1) + A(1, 0)) / s, s / 4, (A(1, 2) + A(2, 1)) / s};
      break;
    default:
      q = {(A(0, 1) - A(1, 0)) / s, (A(0, 2) + A(2, 0)) / s, (A(1, 2) + A(2, 1)) / s, s / 4};
      break;
  }
  if (q.a < 0) q = {-q.a, -q.b, -q.c, -q.d};
  return normalized(q);
}

Quaternion quaternion_from_euler_krylov(double alpha_rad, double beta_rad, double gamma_rad) {
  const double ca = std::cos(alpha_rad / 2), sa = std::sin(alpha_rad / 2);
  const double cb = std::cos(beta_rad / 2), sb = std::sin(beta_rad / 2);
  const double cg = std::cos(gamma_rad / 2), sg = std::sin(gamma_rad / 2);
  return {ca * cb * cg + sa * sb * sg, ca * sb * cg + sa * cb * sg, ca * cb * sg - sa * sb * cg,
          sa * cb * cg - ca * sb * sg};
}

Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle_rad) {
  const Eigen::Vector3d n = axis.normalized();
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d K;
  K << 0, -n.z(), n.y(), n.z(), 0, -n.x(), -n.y(), n.x(), 0;
  return Eigen::Matrix3d::Identity() * c + s * K + (1 - c) * n * n.transpose();
}

Quaternion normalized(const Quaternion& q) {
  const double n = std::sqrt(q.a * q.a + q.b * q.b + q.c * q.c + q.d * q.d);
  return {q.a / n, q.b / n, q.c / n, q.d / n};
}

}  // namespace calstand::calibration
