#include "calib/error_budget.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

namespace sonoservo::host::calib {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Checks every link; returns a sentence naming the first problem, or empty.
std::string check_chain(std::span<const ChainLink> chain, const Eigen::Vector3d& point_in,
                        const char* who) {
  const std::string w = who;
  if (chain.empty()) return w + ": the chain is empty; give at least one link";
  if (!point_in.allFinite()) return w + ": the input point is not finite";
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const ChainLink& l = chain[i];
    std::string id = w;
    id += ": link ";
    id += std::to_string(i);
    id += " (\"";
    id += l.name;
    id += "\")";
    if (!l.nominal.matrix().allFinite()) return id + " has a non-finite transform";
    const Eigen::Matrix3d r = l.nominal.linear();
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0.0) {
      return id + " is not a rigid transform (its rotation is not orthonormal)";
    }
    const Mat6& c = l.covariance;
    if (!c.allFinite()) return id + " has a non-finite covariance";
    const double scale = std::max(c.cwiseAbs().maxCoeff(), 1e-300);
    if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
      return id + " has a covariance that is not symmetric";
    }
    const Eigen::SelfAdjointEigenSolver<Mat6> es(c);
    if (es.eigenvalues()(0) < -1e-9 * scale) {
      id += " has a covariance that is not positive semi-definite (eigenvalue ";
      id += std::to_string(es.eigenvalues()(0));
      id += "); a covariance cannot have negative variance";
      return id;
    }
  }
  return {};
}

double naive_sum(std::span<const ChainLink> chain) {
  double s = 0.0;
  for (const ChainLink& l : chain)
    s += std::sqrt(std::max(l.covariance.block<3, 3>(3, 3).trace(), 0.0));
  return s;
}

// p_out for the chain with each link perturbed by xi[k] (R' = exp(w) R, t' = t + rho).
Eigen::Vector3d map_point(std::span<const ChainLink> chain, std::span<const Vec6> xi,
                          const Eigen::Vector3d& p_in) {
  Eigen::Vector3d p = p_in;
  for (std::size_t j = chain.size(); j-- > 0;) {
    const Iso3& t = chain[j].nominal;
    if (xi[j].isZero(0.0)) {
      p = t * p;  // unperturbed: skip the exponential
    } else {
      p = exp_so3(xi[j].head<3>()) * (t.linear() * p) + t.translation() + xi[j].tail<3>();
    }
  }
  return p;
}

// A square root S of a PSD covariance (C = S S^T) by eigen-decomposition (tolerates rank loss).
Mat6 sqrt_psd(const Mat6& c) {
  const Eigen::SelfAdjointEigenSolver<Mat6> es(c);
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

// Covariance (about the mean) of the chain output with the links in `which` perturbed.
std::pair<Eigen::Matrix3d, Eigen::Vector3d> sample_cov(std::span<const ChainLink> chain,
                                                       const std::vector<Mat6>& roots,
                                                       const std::vector<bool>& which,
                                                       const Eigen::Vector3d& p_in,
                                                       std::size_t samples, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Vec6> xi(chain.size(), Vec6::Zero());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d nominal = map_point(chain, xi, p_in);
  for (std::size_t s = 0; s < samples; ++s) {
    for (std::size_t k = 0; k < chain.size(); ++k) {
      if (!which[k]) continue;
      Vec6 z;
      for (int j = 0; j < 6; ++j) z(j) = normal(rng);
      xi[k] = roots[k] * z;
    }
    // Deviations from the nominal keep the sums well conditioned far from the origin.
    const Eigen::Vector3d d = map_point(chain, xi, p_in) - nominal;
    mean += d;
    second += d * d.transpose();
  }
  const auto n = static_cast<double>(samples);
  mean /= n;
  const Eigen::Matrix3d cov = (second - n * mean * mean.transpose()) / (n - 1.0);
  return {cov, mean};
}

}  // namespace

ChainLink isotropic_link(std::string name, const Iso3& nominal, double rot_rms_deg,
                         double trans_rms_mm) {
  ChainLink l;
  l.name = std::move(name);
  l.nominal = nominal;
  const double rot = rot_rms_deg * kPi / 180.0;
  l.covariance.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity() * (rot * rot / 3.0);
  l.covariance.block<3, 3>(3, 3) =
      Eigen::Matrix3d::Identity() * (trans_rms_mm * trans_rms_mm / 3.0);
  return l;
}

BudgetResult propagate(std::span<const ChainLink> chain, const Eigen::Vector3d& point_in) {
  BudgetResult res;
  if (std::string e = check_chain(chain, point_in, "error budget"); !e.empty()) {
    res.error = std::move(e);
    return res;
  }
  const std::size_t n = chain.size();
  // q[k]: the point in link k's child frame; prefix rotation A_k of T_0_(k-1).
  std::vector<Eigen::Vector3d> q(n);
  Eigen::Vector3d p = point_in;
  for (std::size_t j = n; j-- > 0;) {
    q[j] = p;
    p = chain[j].nominal * p;
  }
  res.point_out = p;
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  res.contribution_mm2.resize(n);
  res.contribution_rms_mm.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Matrix3d& r = chain[k].nominal.linear();
    Eigen::Matrix<double, 3, 6> j;
    j.leftCols<3>() = -a * skew(r * q[k]);
    j.rightCols<3>() = a;
    const Eigen::Matrix3d ck = j * chain[k].covariance * j.transpose();
    res.covariance_mm2 += ck;
    res.contribution_mm2[k] = ck.trace();
    res.contribution_rms_mm[k] = std::sqrt(std::max(ck.trace(), 0.0));
    a = a * r;
  }
  res.rms_mm = std::sqrt(std::max(res.covariance_mm2.trace(), 0.0));
  res.naive_sum_rms_mm = naive_sum(chain);
  res.ok = true;
  return res;
}

BudgetResult monte_carlo(std::span<const ChainLink> chain, const Eigen::Vector3d& point_in,
                         std::size_t samples, std::uint64_t seed) {
  BudgetResult res;
  if (std::string e = check_chain(chain, point_in, "error budget (Monte Carlo)"); !e.empty()) {
    res.error = std::move(e);
    return res;
  }
  if (samples < 10) {
    res.error = "error budget (Monte Carlo): " + std::to_string(samples) +
                " samples are too few; use at least 10 (thousands for a few % precision)";
    return res;
  }
  const std::size_t n = chain.size();
  std::vector<Mat6> roots(n);
  for (std::size_t k = 0; k < n; ++k) roots[k] = sqrt_psd(chain[k].covariance);
  std::mt19937_64 rng(seed);
  const std::vector<Vec6> zero(n, Vec6::Zero());
  res.point_out = map_point(chain, zero, point_in);
  const auto [cov, mean] =
      sample_cov(chain, roots, std::vector<bool>(n, true), point_in, samples, rng);
  res.covariance_mm2 = cov;
  res.mean_offset_mm = mean;
  res.rms_mm = std::sqrt(std::max(cov.trace(), 0.0));
  res.contribution_mm2.resize(n);
  res.contribution_rms_mm.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<bool> only(n, false);
    only[k] = true;
    const auto [ck, mk] = sample_cov(chain, roots, only, point_in, samples, rng);
    res.contribution_mm2[k] = ck.trace();
    res.contribution_rms_mm[k] = std::sqrt(std::max(ck.trace(), 0.0));
  }
  res.naive_sum_rms_mm = naive_sum(chain);
  res.samples = samples;
  res.ok = true;
  return res;
}

}  // namespace sonoservo::host::calib
