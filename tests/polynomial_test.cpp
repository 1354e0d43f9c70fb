#include "toptraj/polynomial.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <span>

namespace toptraj {
namespace {

constexpr double kRootTolerance = 1e-12;

// Coefficients (ascending) of prod (x - r_i), times `scale`.
std::vector<double> from_roots(const std::vector<double>& roots, double scale = 1.0) {
  std::vector<double> coefficients{scale};
  for (double root : roots) {
    std::vector<double> next(coefficients.size() + 1, 0.0);
    for (std::size_t k = 0; k < coefficients.size(); ++k) {
      next[k + 1] += coefficients[k];
      next[k] -= root * coefficients[k];
    }
    coefficients = next;
  }
  return coefficients;
}

TEST(Polynomial, EvaluatesByHorner) {
  const std::vector<double> p{1.0, -2.0, 3.0};  // 1 - 2x + 3x^2
  EXPECT_DOUBLE_EQ(evaluate_polynomial(p, 2.0), 9.0);
  EXPECT_DOUBLE_EQ(evaluate_polynomial(p, 0.0), 1.0);
  EXPECT_EQ(differentiate_polynomial(p), (std::vector<double>{-2.0, 6.0}));
}

TEST(Polynomial, FindsEveryRealRootOfRandomQuintics) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> root(-2.0, 2.0);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> roots(5);
    for (double& r : roots) r = root(rng);
    std::sort(roots.begin(), roots.end());
    bool separated = true;
    for (std::size_t i = 1; i < roots.size(); ++i) separated = separated && roots[i] - roots[i - 1] > 1e-3;
    if (!separated) continue;
    const auto found = real_roots_in_interval(from_roots(roots, 0.5 + trial % 3), -3.0, 3.0);
    ASSERT_EQ(found.size(), roots.size()) << "trial " << trial;
    for (std::size_t i = 0; i < roots.size(); ++i) EXPECT_NEAR(found[i], roots[i], 1e-9) << "trial " << trial;
  }
}

TEST(Polynomial, RootsOutsideTheIntervalAreIgnored) {
  const auto roots = real_roots_in_interval(from_roots({-1.0, 0.5, 4.0}), 0.0, 1.0);
  ASSERT_EQ(roots.size(), 1u);
  EXPECT_NEAR(roots[0], 0.5, kRootTolerance);
}

TEST(Polynomial, DoubleRootIsFoundThroughTheDerivative) {
  // (x - 0.3)^2 (x + 2): the double root touches zero without a sign change.
  const auto coefficients = from_roots({0.3, 0.3, -2.0});
  const auto minimum = minimize_on_interval(coefficients, 0.0, 1.0);
  EXPECT_NEAR(minimum.argument, 0.3, 1e-8);
  EXPECT_NEAR(minimum.value, 0.0, 1e-15);
}

TEST(Polynomial, MaxAbsFindsInteriorExtremum) {
  // v(t) = 3t - 3t^2 on [0, 1] peaks at 0.75 in t = 0.5.
  EXPECT_NEAR(max_abs_on_interval(std::vector<double>{0.0, 3.0, -3.0}, 0.0, 1.0), 0.75, kRootTolerance);
  // A negative extremum counts by its magnitude.
  EXPECT_NEAR(max_abs_on_interval(std::vector<double>{0.0, -3.0, 3.0}, 0.0, 1.0), 0.75, kRootTolerance);
  // Constant and empty polynomials.
  EXPECT_DOUBLE_EQ(max_abs_on_interval(std::vector<double>{-2.0}, 0.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(max_abs_on_interval(std::vector<double>{}, 0.0, 1.0), 0.0);
  // A NaN coefficient is reported, never hidden behind a finite candidate.
  EXPECT_TRUE(std::isnan(max_abs_on_interval(std::vector<double>{std::nan(""), 1.0, 1.0}, 0.0, 1.0)));
}

TEST(Polynomial, FixedRoomVersionsGiveTheSameRootsAndCandidatesInTheSameOrder) {
  // The exact check measures with the versions that write into the caller's array; they must be the allocating
  // ones' values bit for bit, in the same order, and refuse an array without the room they promise to need.
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> root(-2.0, 3.0), coefficient(-5.0, 5.0);
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<double> p(1 + rng() % 11);
    if (trial % 2 == 0) {
      std::vector<double> roots(p.size() - 1);
      for (double& r : roots) r = root(rng);
      p = from_roots(roots, coefficient(rng));
    } else {
      for (double& c : p) c = coefficient(rng);
    }
    const std::vector<double> roots = real_roots_in_interval(p, -1.0, 2.0);
    std::vector<double> room(p.size() + 1, -7.0);
    const int root_count = real_roots_in_interval(p, -1.0, 2.0, std::span(room).first(p.size() - 1));
    ASSERT_EQ(root_count, static_cast<int>(roots.size()));
    for (int i = 0; i < root_count; ++i) EXPECT_EQ(room[i], roots[i]);
    const std::vector<double> candidates = extremum_candidates(p, -1.0, 2.0);
    const int candidate_count = extremum_candidates(p, -1.0, 2.0, room);
    ASSERT_EQ(candidate_count, static_cast<int>(candidates.size()));
    for (int i = 0; i < candidate_count; ++i) EXPECT_EQ(room[i], candidates[i]);
    compared += root_count + candidate_count;
  }
  EXPECT_GT(compared, 2000);
  const std::vector<double> quadratic{1.0, 0.0, -1.0};
  std::vector<double> small(1);
  EXPECT_THROW(real_roots_in_interval(quadratic, -2.0, 2.0, small), std::invalid_argument);
  EXPECT_THROW(extremum_candidates(quadratic, -2.0, 2.0, std::span(small).first(0)), std::invalid_argument);
}

TEST(Polynomial, DegreeBeyondTheSupportedOneIsRefused) {
  EXPECT_THROW(real_roots_in_interval(std::vector<double>(30, 1.0), 0.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace toptraj
