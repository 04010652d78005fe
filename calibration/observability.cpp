#include "calibration/observability.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace calstand::calibration {

namespace {

constexpr double kDropCoefficient = 0.05;  // relative to the largest, in a combination

std::string coefficient_text(double c) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", c);
  return buf;
}

}  // namespace

std::string combination_name(const Vector9d& v) {
  // Largest magnitude 1, the first coefficient kept positive: one spelling per direction.
  const double vmax = v.cwiseAbs().maxCoeff();
  if (vmax == 0.0) return "";
  int first = 0;
  while (std::abs(v(first)) < kDropCoefficient * vmax) ++first;
  const Vector9d w = v / (v(first) > 0 ? vmax : -vmax);
  std::string out;
  for (int i = 0; i < 9; ++i) {
    const double c = w(i);
    if (std::abs(c) < kDropCoefficient) continue;
    const double mag = std::abs(c);
    if (out.empty()) {
      if (c < 0) out += "-";
    } else {
      out += c < 0 ? " - " : " + ";
    }
    if (std::abs(mag - 1.0) > 5e-4) out += coefficient_text(mag) + "*";
    out += kParameterNames[i];
  }
  return out;
}

int numerical_rank(const Eigen::VectorXd& s) {
  const double smax = s.size() > 0 ? s(0) : 0.0;
  int rank = 0;
  if (smax > 0 && std::isfinite(smax))
    while (rank < s.size() && s(rank) > kRelativeRankThreshold * smax) ++rank;
  return rank;
}

ObservabilityReport analyse_observability(const Eigen::MatrixXd& J) {
  if (J.cols() != 9) throw std::invalid_argument("analyse_observability: J needs 9 columns");
  return analyse_observability(DesignSvd(J));
}

ObservabilityReport analyse_observability(const DesignSvd& svd) {
  if (svd.V().cols() != 9) throw std::invalid_argument("analyse_observability: J needs 9 columns");
  ObservabilityReport rep;
  const Eigen::VectorXd& s = svd.singular_values();
  const Eigen::MatrixXd& V = svd.V();
  const double smax = s(0);
  const int rank = numerical_rank(s);
  rep.rank = rank;
  rep.condition_number = rank > 0 ? smax / s(rank - 1) : 0.0;
  rep.null_space = V.rightCols(9 - rank);

  Eigen::MatrixXd N = rep.null_space;
  for (int i = 0; i < 9; ++i) rep.estimable[i] = N.row(i).norm() <= kEstimableTolerance;

  // Parameters lying in the null space by themselves: named alone, then projected out.
  std::vector<int> alone;
  for (int i = 0; i < 9; ++i)
    if (N.cols() > 0 && N.row(i).norm() >= 1.0 - kEstimableTolerance) alone.push_back(i);
  for (int i : alone) rep.unobservable.push_back(kParameterNames[i]);
  if (!alone.empty() && static_cast<int>(alone.size()) < N.cols()) {
    // Remaining null directions: orthogonal complement of the named unit vectors inside N.
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(9, 9);
    for (int i : alone) P(i, i) = 0.0;
    const Eigen::MatrixXd R = P * N;
    const Eigen::JacobiSVD<Eigen::MatrixXd> rs(R, Eigen::ComputeThinU);
    const int k = static_cast<int>(N.cols() - alone.size());
    N = rs.matrixU().leftCols(k);
  } else if (!alone.empty()) {
    N.resize(9, 0);
  }

  // Reduced row-echelon form of Nᵀ (k × 9): each row a combination led by one parameter.
  Eigen::MatrixXd E = N.transpose();
  const int k = static_cast<int>(E.rows());
  int row = 0;
  for (int col = 0; col < 9 && row < k; ++col) {
    Eigen::Index piv = 0;
    const double m = E.col(col).segment(row, k - row).cwiseAbs().maxCoeff(&piv);
    if (m < kEstimableTolerance) continue;
    E.row(row).swap(E.row(row + piv));
    E.row(row) /= E(row, col);
    for (int r = 0; r < k; ++r)
      if (r != row) E.row(r) -= E(r, col) * E.row(row);
    ++row;
  }
  for (int r = 0; r < row; ++r) rep.unobservable.push_back(combination_name(E.row(r).transpose()));

  // (JᵀJ)⁺ = V_r Σ_r⁻² V_rᵀ, then restricted to the estimable parameters.
  Matrix9d cov = Matrix9d::Zero();
  for (int i = 0; i < rank; ++i) cov += V.col(i) * V.col(i).transpose() / (s(i) * s(i));
  for (int i = 0; i < 9; ++i)
    if (!rep.estimable[i]) {
      cov.row(i).setZero();
      cov.col(i).setZero();
    }
  rep.covariance_unit = cov;
  return rep;
}

}  // namespace calstand::calibration
