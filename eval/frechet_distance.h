// The Fréchet distance between two Gaussians, as FID and FVD compare the feature distributions
// of real and generated images or clips.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace doppel::eval {

// ‖μ1 − μ2‖² + tr(Σ1 + Σ2 − 2 (Σ1^½ Σ2 Σ1^½)^½): the squared distance, the figure FID/FVD report.
// Covariances must be symmetric positive semi-definite of the means' size; eigenvalues a rounding
// error below zero count as zero.
double frechet_distance(const Eigen::VectorXd& mean1, const Eigen::MatrixXd& cov1,
                        const Eigen::VectorXd& mean2, const Eigen::MatrixXd& cov2);

// The same between the sample means and (unbiased, n − 1) covariances of two feature sets; each
// needs at least two samples of one dimension.
double frechet_distance(const std::vector<Eigen::VectorXd>& samples1,
                        const std::vector<Eigen::VectorXd>& samples2);

}  // namespace doppel::eval
