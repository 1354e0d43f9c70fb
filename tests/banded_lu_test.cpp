#include "laws/banded_lu.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace toptraj::detail {
namespace {

struct BandedSystem {
  std::vector<BandedLu::Entry> entries;
  Eigen::MatrixXd dense;
};

// A random n x n matrix with `lower` subdiagonals and `upper` superdiagonals; with `zero_diagonal` its diagonal is
// zero, so that no step can do without a row interchange.
BandedSystem random_banded(int n, int lower, int upper, bool zero_diagonal, std::mt19937& random) {
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  BandedSystem system{{}, Eigen::MatrixXd::Zero(n, n)};
  for (int row = 0; row < n; ++row)
    for (int column = std::max(0, row - lower); column <= std::min(n - 1, row + upper); ++column) {
      if (zero_diagonal && row == column) continue;
      const double entry = value(random);
      system.entries.push_back({row, column, entry});
      system.dense(row, column) += entry;
    }
  return system;
}

TEST(BandedLu, SolvesRandomBandedSystemsAsADenseLuDoes) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  int checked = 0;
  for (const bool zero_diagonal : {false, true})
    for (const int n : {1, 2, 5, 40, 300})
      for (const int lower : {0, 1, 3})
        for (const int upper : {0, 2, 4}) {
          if (zero_diagonal && (lower == 0 || upper == 0)) continue;  // singular by construction
          const BandedSystem system = random_banded(n, lower, upper, zero_diagonal, random);
          const Eigen::PartialPivLU<Eigen::MatrixXd> dense(system.dense);
          if (dense.rcond() < 1e-10) continue;  // too ill-conditioned to compare solutions
          const Eigen::MatrixXd right_hand_sides = Eigen::MatrixXd::NullaryExpr(n, 3, [&] { return value(random); });
          const std::optional<BandedLu> lu = BandedLu::factorize(n, lower, upper, system.entries);
          ASSERT_TRUE(lu) << "n " << n << ", bandwidths " << lower << " and " << upper;
          Eigen::MatrixXd solutions = right_hand_sides;
          lu->solve(solutions);
          // The backward error, which partial pivoting keeps at a small multiple of the rounding.
          const double residual = (system.dense * solutions - right_hand_sides).cwiseAbs().maxCoeff() /
                                  (system.dense.cwiseAbs().rowwise().sum().maxCoeff() * solutions.cwiseAbs().maxCoeff() +
                                   right_hand_sides.cwiseAbs().maxCoeff());
          EXPECT_LT(residual, 1e-13) << "n " << n << ", bandwidths " << lower << " and " << upper;
          EXPECT_LT((solutions - dense.solve(right_hand_sides)).cwiseAbs().maxCoeff(),
                    1e-8 * std::max(1.0, solutions.cwiseAbs().maxCoeff()));
          ++checked;
        }
  EXPECT_GT(checked, 50);
}

TEST(BandedLu, EntriesAtOnePositionAddUp) {
  const std::optional<BandedLu> lu = BandedLu::factorize(1, 0, 0, {{0, 0, 1.5}, {0, 0, 2.5}});
  ASSERT_TRUE(lu);
  Eigen::MatrixXd x = Eigen::MatrixXd::Constant(1, 1, 8.0);
  lu->solve(x);
  EXPECT_EQ(x(0, 0), 2.0);
}

TEST(BandedLu, ASingularMatrixHasNoFactorization) {
  // Rows 0 and 1 are equal; row 2 is independent of them.
  const std::vector<BandedLu::Entry> entries{{0, 0, 1.0}, {0, 1, 2.0}, {1, 0, 1.0}, {1, 1, 2.0}, {2, 2, 3.0}};
  EXPECT_FALSE(BandedLu::factorize(3, 1, 1, entries));
  EXPECT_FALSE(BandedLu::factorize(2, 1, 1, {{0, 1, 1.0}, {1, 1, 1.0}}));  // a zero first column
}

TEST(BandedLu, ANonFiniteEntryHasNoFactorization) {
  EXPECT_FALSE(BandedLu::factorize(2, 1, 1, {{0, 0, 1.0}, {1, 1, std::numeric_limits<double>::quiet_NaN()}}));
  EXPECT_FALSE(BandedLu::factorize(1, 0, 0, {{0, 0, std::numeric_limits<double>::infinity()}}));
}

TEST(BandedLu, EntriesOutsideTheBandOrTheMatrixAreRejectedByName) {
  try {
    BandedLu::factorize(4, 1, 1, {{0, 2, 1.0}});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("entry (0, 2) is outside the band"), std::string::npos) << error.what();
  }
  EXPECT_THROW(BandedLu::factorize(2, 1, 1, {{2, 1, 1.0}}), std::invalid_argument);
  EXPECT_THROW(BandedLu::factorize(2, -1, 1, {}), std::invalid_argument);
  const std::optional<BandedLu> lu = BandedLu::factorize(2, 0, 0, {{0, 0, 1.0}, {1, 1, 1.0}});
  ASSERT_TRUE(lu);
  Eigen::MatrixXd wrong_size(3, 1);
  EXPECT_THROW(lu->solve(wrong_size), std::invalid_argument);
}

}  // namespace
}  // namespace toptraj::detail
