#include "eval/frechet_distance.h"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "core/error.h"

namespace doppel::eval {
namespace {

Eigen::MatrixXd symmetric_sqrt(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  const Eigen::VectorXd root = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return eig.eigenvectors() * root.asDiagonal() * eig.eigenvectors().transpose();
}

void mean_and_covariance(const std::vector<Eigen::VectorXd>& s, Eigen::Index dim, const char* which,
                         Eigen::VectorXd& mean, Eigen::MatrixXd& cov) {
  if (s.size() < 2)
    throw UsageError(std::string("Fréchet distance: the ") + which + " set needs at least 2 samples, has " +
                     std::to_string(s.size()));
  mean = Eigen::VectorXd::Zero(dim);
  for (const auto& v : s) {
    if (v.size() != dim)
      throw UsageError(std::string("Fréchet distance: ") + which + " features of size " + std::to_string(v.size()) +
                       ", expected " + std::to_string(dim));
    mean += v;
  }
  mean /= double(s.size());
  cov = Eigen::MatrixXd::Zero(dim, dim);
  for (const auto& v : s) cov.noalias() += (v - mean) * (v - mean).transpose();
  cov /= double(s.size() - 1);
}

}  // namespace

double frechet_distance(const Eigen::VectorXd& mean1, const Eigen::MatrixXd& cov1,
                        const Eigen::VectorXd& mean2, const Eigen::MatrixXd& cov2) {
  const Eigen::Index n = mean1.size();
  if (mean2.size() != n || cov1.rows() != n || cov1.cols() != n || cov2.rows() != n || cov2.cols() != n)
    throw UsageError("Fréchet distance: means and covariances of different sizes");
  const Eigen::MatrixXd root1 = symmetric_sqrt(cov1);
  const Eigen::MatrixXd inner = root1 * cov2 * root1;
  // Symmetric in exact arithmetic; the average removes the rounding that would break the solver's premise.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig((inner + inner.transpose()) / 2, Eigen::EigenvaluesOnly);
  const double cross = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().sum();
  return (mean1 - mean2).squaredNorm() + cov1.trace() + cov2.trace() - 2 * cross;
}

double frechet_distance(const std::vector<Eigen::VectorXd>& samples1,
                        const std::vector<Eigen::VectorXd>& samples2) {
  const Eigen::Index dim = samples1.empty() ? 0 : samples1[0].size();
  Eigen::VectorXd m1, m2;
  Eigen::MatrixXd c1, c2;
  mean_and_covariance(samples1, dim, "first", m1, c1);
  mean_and_covariance(samples2, dim, "second", m2, c2);
  return frechet_distance(m1, c1, m2, c2);
}

}  // namespace doppel::eval
