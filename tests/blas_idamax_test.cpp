// BLAS's idamax_ for the whole program (src/nlp/ipopt/blas_idamax.hpp): the same index as the BLAS library's own
// routine on random vectors with ties, zeros of both signs, infinities and NaNs, at every stride and length edge;
// and Ipopt's calls reach this definition.
#include "nlp/ipopt/blas_idamax.hpp"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <limits>
#include <random>
#include <vector>

#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/trapezoid_nlp.hpp"
#include "test_support.hpp"

extern "C" int idamax_(const int* n, const double* x, const int* stride);

namespace toptraj {
namespace {

using Idamax = int (*)(const int*, const double*, const int*);

// The BLAS library's own idamax_, not this program's.
Idamax library_idamax() {
  for (const char* library : {"libblas.so.3", "libblas.so"})
    if (void* handle = dlopen(library, RTLD_NOW | RTLD_LOCAL))
      if (void* symbol = dlsym(handle, "idamax_")) return reinterpret_cast<Idamax>(symbol);
  return nullptr;
}

TEST(BlasIdamax, TheLibrarysIndexForEveryInput) {
  const Idamax library = library_idamax();
  ASSERT_NE(library, nullptr) << "no BLAS library to compare with";
  ASSERT_NE(library, &idamax_) << "dlsym found this program's definition, not the library's";
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> value(-3.0, 3.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), infinity = std::numeric_limits<double>::infinity();
  const double specials[] = {0.0, -0.0, nan, -nan, infinity, -infinity, 3.0, -3.0};
  const int trials = testing::long_tests() ? 200000 : 20000;
  for (int trial = 0; trial < trials; ++trial) {
    // -2 .. 37 values, one trial in ten up to 2,000 (many vector steps)
    const int n = trial % 10 == 9 ? static_cast<int>(rng() % 2000) + 1 : static_cast<int>(rng() % 40) - 2;
    const int stride = trial % 7 == 0 ? static_cast<int>(rng() % 4) - 1 : 1;  // -1 .. 2, mostly 1
    std::vector<double> x(static_cast<std::size_t>(std::max(1, n) * std::max(1, stride)));
    for (double& v : x) v = value(rng);
    if (trial % 3 == 0) x[rng() % x.size()] = specials[rng() % std::size(specials)];
    if (trial % 5 == 0) x[rng() % x.size()] = specials[rng() % std::size(specials)];
    if (trial % 11 == 0) x[0] = specials[rng() % std::size(specials)];
    if (trial % 4 == 0)  // ties of the largest magnitude
      for (std::size_t i = 0; i < x.size(); i += 1 + rng() % 5) x[i] = (rng() % 2 != 0 ? 2.5 : -2.5);
    ASSERT_EQ(idamax_(&n, x.data(), &stride), library(&n, x.data(), &stride))
        << "trial " << trial << ", n " << n << ", stride " << stride;
  }
}

TEST(BlasIdamax, NamedCases) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto index = [](std::vector<double> x, int stride = 1) {
    const int n = static_cast<int>(x.size()) / std::max(1, stride);
    return idamax_(&n, x.data(), &stride);
  };
  EXPECT_EQ(index({}), 0);
  EXPECT_EQ(index({1.0, 2.0}, 0), 0);
  EXPECT_EQ(index({1.0, 2.0}, -1), 0);
  EXPECT_EQ(index({-7.0}), 1);
  EXPECT_EQ(index({1.0, -3.0, 3.0, 2.0, 0.0, 1.0}), 2);  // the first of a tie
  EXPECT_EQ(index({nan, 5.0, 9.0, 1.0, 2.0, 3.0}), 1);   // a NaN first is never exceeded
  EXPECT_EQ(index({1.0, nan, 0.5, nan, 2.0, 0.0, 0.0, 1.5, 1.0}), 5);  // NaNs elsewhere are skipped
  EXPECT_EQ(index({1.0, nan, nan, nan, nan, nan}), 1);
  EXPECT_EQ(index({0.0, -0.0, 0.0, -0.0, 0.0, 0.0}), 1);
  EXPECT_EQ(index({1.0, 9.0, 2.0, 3.0, 4.0, 99.0}, 2), 3);  // stride 2 reads 1, 2, 4
}

TEST(BlasIdamax, IpoptsMaxNormsReachThisDefinition) {
  std::mt19937_64 rng(3);
  testing::RandomProblemOptions shape;
  shape.min_joints = shape.max_joints = 7;
  shape.min_waypoints = shape.max_waypoints = 10;
  shape.max_tolerance = 0.0;
  const TrapezoidNlp nlp(testing::random_problem(rng, shape));
  const long long before = detail::blas_idamax_calls();
  NlpRunOptions options;
  options.unpivoted_kkt_factorization = true;
  const NlpRun run = detail::ipopt_backend().solve(nlp, nlp.cold_start(), options);
  EXPECT_TRUE(run.converged) << run.status;
  EXPECT_GT(detail::blas_idamax_calls(), before + run.iterations);
}

}  // namespace
}  // namespace toptraj
