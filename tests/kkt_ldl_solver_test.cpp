// SuiteSparse's factorization in MA27's calling convention (src/nlp/ipopt/kkt_ldl_solver.*), called as Ipopt
// calls it, against dense linear algebra: solutions, the number of negative eigenvalues (Ipopt's inertia
// test), singularity, duplicate entries, and the space protocol.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cstdio>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "nlp/ipopt/kkt_ldl_solver.hpp"
#include "test_support.hpp"

extern "C" {
#include <ldl.h>
}

namespace toptraj::detail {
namespace {

// A symmetric matrix as Ipopt hands it over: triplets with indices from 1.
struct Triplets {
  int n = 0;
  std::vector<int> rows, columns;
  std::vector<double> values;
  void add(int row, int column, double value) {
    rows.push_back(row + 1);
    columns.push_back(column + 1);
    values.push_back(value);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd matrix = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < values.size(); ++k) {
      const int i = rows[k] - 1, j = columns[k] - 1;
      matrix(i, j) += values[k];
      if (i != j) matrix(j, i) += values[k];
    }
    return matrix;
  }
};

// The calls of Ipopt's MA27 interface (IpMa27TSolverInterface): analyse, allocate what INFO(5)/INFO(6) ask for,
// factorize (enlarging the arrays when asked), solve.
struct Ma27Session {
  int icntl[30];
  double cntl[5];
  int info[20];
  int n = 0, nz = 0, steps = 0, work_size = 0;
  std::vector<int> keep, iw, iw1;
  std::vector<double> a;

  int analyse(const Triplets& matrix) {
    kkt_ldl_ma27::defaults(icntl, cntl);
    cntl[0] = 1e-8;  // Ipopt's ma27_pivtol
    n = matrix.n;
    nz = static_cast<int>(matrix.values.size());
    keep.assign(3 * static_cast<std::size_t>(std::max(n, 1)), 0);
    iw.assign(2 * (2 * static_cast<std::size_t>(nz) + 3 * static_cast<std::size_t>(std::max(n, 1)) + 1), 0);
    iw1.assign(2 * static_cast<std::size_t>(std::max(n, 1)), 0);
    int iw_size = static_cast<int>(iw.size()), iflag = 0;
    double operations = 0.0;
    kkt_ldl_ma27::analyse(&n, &nz, matrix.rows.data(), matrix.columns.data(), iw.data(), &iw_size, keep.data(),
                          iw1.data(), &steps, &iflag, icntl, cntl, info, &operations);
    if (info[0] == 0) {
      iw.assign(static_cast<std::size_t>(info[5]), -7);  // uninitialized, as new[] gives it
      a.assign(static_cast<std::size_t>(std::max(nz, info[4])), -7.0);
    }
    return info[0];
  }

  int factorize(const Triplets& matrix) {
    for (int attempt = 0; attempt < 4; ++attempt) {
      std::copy(matrix.values.begin(), matrix.values.end(), a.begin());
      int a_size = static_cast<int>(a.size()), iw_size = static_cast<int>(iw.size());
      kkt_ldl_ma27::factorize(&n, &nz, matrix.rows.data(), matrix.columns.data(), a.data(), &a_size, iw.data(),
                              &iw_size, keep.data(), &steps, &work_size, iw1.data(), icntl, cntl, info);
      if (info[0] == -3) iw.assign(static_cast<std::size_t>(2 * info[1]), -7);
      else if (info[0] == -4) a.assign(static_cast<std::size_t>(2 * info[1]), -7.0);
      else return info[0];
    }
    return info[0];
  }

  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) {
    Eigen::VectorXd solution = rhs;
    std::vector<double> work(static_cast<std::size_t>(work_size));
    int a_size = static_cast<int>(a.size()), iw_size = static_cast<int>(iw.size());
    kkt_ldl_ma27::solve(&n, a.data(), &a_size, iw.data(), &iw_size, work.data(), &work_size, solution.data(),
                        iw1.data(), &steps, icntl, cntl);
    return solution;
  }
};

int negative_eigenvalues(const Eigen::MatrixXd& matrix) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(matrix);
  return static_cast<int>((eigen.eigenvalues().array() < 0.0).count());
}

// A random KKT system [H + Sigma, J'; J, -delta I]: H a random symmetric band, Sigma > 0 on most variables
// (barrier terms, up to `barrier_range` decades either side of 1), J a random sparse Jacobian in which every
// row has an entry, delta 0 or small (Ipopt's constraint regularization). Lower triangle only. With
// `convex`, H + Sigma is diagonally dominant (so the system is quasi-definite); otherwise H's diagonal is
// often zero (linear variables) and H + Sigma indefinite.
Triplets random_kkt(std::mt19937_64& rng, int variables, int constraints, bool regularized, bool convex,
                    double barrier_range) {
  std::uniform_real_distribution<double> value(-1.0, 1.0), decades(-barrier_range, barrier_range);
  std::bernoulli_distribution coin(0.5), rare(0.15);
  Triplets matrix;
  matrix.n = variables + constraints;
  for (int i = 0; i < variables; ++i) {
    double diagonal = convex ? 2.5 : (coin(rng) ? value(rng) : 0.0);
    if (convex || !rare(rng)) diagonal += std::pow(10.0, decades(rng));
    matrix.add(i, i, diagonal);
    if (i + 1 < variables && coin(rng)) matrix.add(i + 1, i, value(rng));
  }
  for (int c = 0; c < constraints; ++c) {
    const int row = variables + c;
    std::uniform_int_distribution<int> column(0, variables - 1);
    const int entries = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < entries; ++e) matrix.add(row, column(rng), value(rng) + (coin(rng) ? 2.0 : -2.0));
    matrix.add(row, row, regularized ? -1e-8 : 0.0);
  }
  return matrix;
}

struct RandomKktOutcome {
  int nonsingular = 0;       // draws whose dense LU has full rank
  int factorized = 0;        // of those, factorized without a zero pivot
  int right_inertia = 0;     // of those, with the dense eigenvalues' count of negatives
  int accurate = 0;          // of those, residual within 1e-8 relative (after one refinement step)
};

RandomKktOutcome solve_random_kkt_systems(int cases, bool convex, bool always_regularized, double barrier_range,
                                          std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  RandomKktOutcome outcome;
  for (int trial = 0; trial < cases; ++trial) {
    const int variables = 2 + static_cast<int>(rng() % 30);
    const int constraints = 1 + static_cast<int>(rng() % variables);
    const Triplets matrix =
        random_kkt(rng, variables, constraints, always_regularized || trial % 2 == 1, convex, barrier_range);
    const Eigen::MatrixXd dense = matrix.dense();
    if (Eigen::FullPivLU<Eigen::MatrixXd>(dense).rank() < matrix.n) continue;
    ++outcome.nonsingular;
    const KktConstraintRowsHint hint(constraints);
    Ma27Session session;
    EXPECT_EQ(session.analyse(matrix), 0);
    const int flag = session.factorize(matrix);
    EXPECT_TRUE(flag == 0 || flag == 3) << "flag " << flag;
    if (flag != 0) continue;
    ++outcome.factorized;
    if (session.info[14] == negative_eigenvalues(dense)) ++outcome.right_inertia;
    Eigen::VectorXd rhs(matrix.n);
    for (int i = 0; i < matrix.n; ++i) rhs[i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    Eigen::VectorXd solution = session.solve(rhs);
    solution += session.solve(rhs - dense * solution);  // one step of iterative refinement, as Ipopt does
    if ((dense * solution - rhs).norm() <= 1e-8 * (dense.norm() * solution.norm() + rhs.norm())) ++outcome.accurate;
  }
  return outcome;
}

TEST(KktLdlSolver, SolvesQuasiDefiniteSystemsExactlyWithTheirInertia) {
  // H + Sigma positive definite, constraint block -delta I < 0: any symmetric ordering has an LDL' factor
  // (Vanderbei 1995, "Symmetric quasidefinite matrices"), with one negative pivot per constraint row.
  const int cases = testing::long_tests() ? 4000 : 400;
  const RandomKktOutcome outcome = solve_random_kkt_systems(cases, true, true, 4.0, 20261215);
  EXPECT_EQ(outcome.nonsingular, cases);
  EXPECT_EQ(outcome.factorized, outcome.nonsingular);
  EXPECT_EQ(outcome.right_inertia, outcome.factorized);
  EXPECT_EQ(outcome.accurate, outcome.factorized);
}

TEST(KktLdlSolver, IndefiniteInteriorPointSystemsMostlyFactorizeWithTheirInertia) {
  // Without pivoting an indefinite system can meet a zero pivot (reported: Ipopt regularizes; e.g. an
  // unregularized constraint row whose variables' eliminations cancel) or lose accuracy (Ipopt's residual test
  // sees it; the adapter then retries with MUMPS). The figures are printed; the bounds are floors below them.
  const int cases = testing::long_tests() ? 4000 : 400;
  const RandomKktOutcome outcome = solve_random_kkt_systems(cases, false, false, 8.0, 42);
  EXPECT_GT(outcome.nonsingular, cases * 2 / 5);  // the random Jacobians are often rank deficient
  EXPECT_GT(outcome.factorized, outcome.nonsingular * 9 / 10);
  EXPECT_GT(outcome.right_inertia, outcome.factorized * 9 / 10);
  EXPECT_GT(outcome.accurate, outcome.factorized * 8 / 10);
  std::printf("indefinite draws: %d nonsingular, %d factorized, %d right inertia, %d accurate\n",
              outcome.nonsingular, outcome.factorized, outcome.right_inertia, outcome.accurate);
}

TEST(KktLdlSolver, ConstraintRowsWithZeroDiagonalAreEliminatedAfterAVariable) {
  // [[2, 1], [1, 0]]: a variable and its constraint; pivoting on the constraint first would divide by zero.
  Triplets matrix;
  matrix.n = 2;
  matrix.add(1, 1, 0.0);
  matrix.add(0, 0, 2.0);
  matrix.add(1, 0, 1.0);
  for (int hint_rows : {0, 1}) {
    const KktConstraintRowsHint hint(hint_rows);
    Ma27Session session;
    ASSERT_EQ(session.analyse(matrix), 0);
    ASSERT_EQ(session.factorize(matrix), 0) << "hint " << hint_rows;
    EXPECT_EQ(session.info[14], 1);
    const Eigen::VectorXd solution = session.solve(Eigen::Vector2d(3.0, 1.0));
    EXPECT_NEAR(solution[0], 1.0, 1e-15);
    EXPECT_NEAR(solution[1], 1.0, 1e-15);
  }
}

TEST(KktLdlSolver, AFreeVariableAndItsConstraintBothWithZeroDiagonalFollowAThirdRow) {
  // Rows: a bounded variable x (diagonal 4), a free variable y (diagonal 0), a constraint x + y = b (diagonal 0).
  // Only after x is eliminated can the constraint, then y, be pivoted on.
  Triplets matrix;
  matrix.n = 3;
  matrix.add(1, 1, 0.0);
  matrix.add(2, 2, 0.0);
  matrix.add(0, 0, 4.0);
  matrix.add(2, 0, 1.0);
  matrix.add(2, 1, 1.0);
  const KktConstraintRowsHint hint(1);
  Ma27Session session;
  ASSERT_EQ(session.analyse(matrix), 0);
  ASSERT_EQ(session.factorize(matrix), 0);
  EXPECT_EQ(session.info[14], negative_eigenvalues(matrix.dense()));
  const Eigen::Vector3d rhs(1.0, 2.0, 3.0);
  EXPECT_LT((matrix.dense() * session.solve(rhs) - rhs).norm(), 1e-14);
}

TEST(KktLdlSolver, DuplicateAndTransposedEntriesAreSummedAsMa27SumsThem) {
  Triplets split, whole;
  split.n = whole.n = 3;
  whole.add(0, 0, 3.0);
  whole.add(1, 1, 5.0);
  whole.add(2, 2, -2.0);
  whole.add(1, 0, 1.5);
  whole.add(2, 1, 0.5);
  split.add(0, 0, 1.0);
  split.add(0, 0, 2.0);
  split.add(1, 1, 5.0);
  split.add(2, 2, -2.0);
  split.add(1, 0, 1.0);
  split.add(0, 1, 0.5);  // the same entry, given in the upper triangle
  split.add(2, 1, 0.5);
  ASSERT_EQ(split.dense(), whole.dense());
  Ma27Session session;
  ASSERT_EQ(session.analyse(split), 0);
  ASSERT_EQ(session.factorize(split), 0);
  const Eigen::Vector3d rhs(1.0, -1.0, 2.0);
  const Eigen::Vector3d expected = whole.dense().lu().solve(rhs);
  EXPECT_LT((session.solve(rhs) - expected).norm(), 1e-14);
  EXPECT_EQ(session.info[14], 1);
}

TEST(KktLdlSolver, ASingularMatrixIsReportedAsRankDeficient) {
  Triplets matrix;  // [[1, 1], [1, 1]]
  matrix.n = 2;
  matrix.add(0, 0, 1.0);
  matrix.add(1, 1, 1.0);
  matrix.add(1, 0, 1.0);
  Ma27Session session;
  ASSERT_EQ(session.analyse(matrix), 0);
  EXPECT_EQ(session.factorize(matrix), 3);
}

TEST(KktLdlSolver, RefactorizingNewValuesOfTheSameStructureStaysExact) {
  std::mt19937_64 rng(7);
  Triplets matrix = random_kkt(rng, 20, 8, true, false, 4.0);
  const KktConstraintRowsHint hint(8);
  Ma27Session session;
  ASSERT_EQ(session.analyse(matrix), 0);
  int compared = 0;
  for (int round = 0; round < 5; ++round) {
    for (double& value : matrix.values) value *= 1.0 + 0.1 * round;
    const Eigen::MatrixXd dense = matrix.dense();
    if (Eigen::FullPivLU<Eigen::MatrixXd>(dense).rank() < matrix.n) continue;
    ASSERT_EQ(session.factorize(matrix), 0) << "round " << round;
    EXPECT_EQ(session.info[14], negative_eigenvalues(dense));
    const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(matrix.n, -1.0, 1.0);
    EXPECT_LT((dense * session.solve(rhs) - rhs).norm(), 1e-8 * dense.norm());
    ++compared;
  }
  EXPECT_EQ(compared, 5);  // every round's matrix is nonsingular for this seed
}

// The same system (same entries) with every variable's diagonal raised by `delta` (Ipopt's Hessian
// regularization), which fills the zero diagonals: the delayed rows change.
Triplets regularized(Triplets matrix, int variables, double delta) {
  for (std::size_t k = 0; k < matrix.values.size(); ++k)
    if (matrix.rows[k] == matrix.columns[k] && matrix.rows[k] <= variables) matrix.values[k] += delta;
  return matrix;
}

TEST(KktLdlSolver, AlternatingDelayedRowsAndInterleavedSystemsGiveFreshSessionsFactorsBitForBit) {
  // One session refactorizes its system with and without regularization (the rows with zero diagonal come and
  // go: the analyses come from the per-thread cache after the first of each), while another session of the same
  // size but another structure factorizes in between. Every solve must equal, bit for bit, that of a fresh
  // session that factorizes only that matrix.
  const int variables = 20, constraints = 8;
  const KktConstraintRowsHint hint(constraints);
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(variables + constraints, -1.0, 2.0);
  // A fresh session's solution, or nothing when its factorization meets a zero pivot.
  const auto fresh_solution = [&](const Triplets& matrix) -> std::optional<Eigen::VectorXd> {
    Ma27Session fresh;
    if (fresh.analyse(matrix) != 0 || fresh.factorize(matrix) != 0) return std::nullopt;
    return fresh.solve(rhs);
  };
  std::mt19937_64 rng(5);
  Triplets plain, filled, other;
  std::optional<Eigen::VectorXd> plain_solution, filled_solution, other_solution;
  for (int draw = 0; draw < 200 && !(plain_solution && filled_solution && other_solution); ++draw) {
    plain = random_kkt(rng, variables, constraints, false, false, 4.0);
    filled = regularized(plain, variables, 1e-4);
    other = random_kkt(rng, variables, constraints, false, false, 4.0);
    bool zero_diagonal = false;
    for (int i = 0; i < variables; ++i) zero_diagonal = zero_diagonal || plain.dense()(i, i) == 0.0;
    if (!zero_diagonal) continue;
    plain_solution = fresh_solution(plain);
    filled_solution = fresh_solution(filled);
    other_solution = fresh_solution(other);
  }
  ASSERT_TRUE(plain_solution && filled_solution && other_solution);
  Ma27Session session, interleaved;
  ASSERT_EQ(session.analyse(plain), 0);
  ASSERT_EQ(interleaved.analyse(other), 0);
  for (int round = 0; round < 6; ++round) {
    const bool with_delta = round % 2 == 1;
    ASSERT_EQ(session.factorize(with_delta ? filled : plain), 0) << "round " << round;
    for (int i = 0; i < plain.n; ++i)
      ASSERT_EQ(session.solve(rhs)[i], (with_delta ? *filled_solution : *plain_solution)[i]) << "round " << round << ", row " << i;
    ASSERT_EQ(interleaved.factorize(other), 0);
    for (int i = 0; i < other.n; ++i) ASSERT_EQ(interleaved.solve(rhs)[i], (*other_solution)[i]) << "round " << round;
  }
  EXPECT_LT((plain.dense() * *plain_solution - rhs).norm(), 1e-8 * plain.dense().norm());
}

// SuiteSparse's own LDL (ldl_symbolic, ldl_numeric and its solves) on the matrix permuted by the session's
// ordering (IW after its 4-integer header), entries placed in the order given as the session places them: the
// solution, or nothing when ldl_numeric meets a zero pivot.
std::optional<Eigen::VectorXd> suitesparse_solution(const Triplets& matrix, const std::vector<int>& iw,
                                                    const Eigen::VectorXd& rhs, int& negative_pivots) {
  const int n = matrix.n;
  std::vector<int> order(iw.begin() + 4, iw.begin() + 4 + n), inverse(n);
  for (int k = 0; k < n; ++k) inverse[order[k]] = k;
  std::vector<int> columns(n + 1, 0), next(n), rows(matrix.values.size());
  std::vector<double> values(matrix.values.size());
  for (std::size_t e = 0; e < matrix.values.size(); ++e)
    ++columns[1 + std::max(inverse[matrix.rows[e] - 1], inverse[matrix.columns[e] - 1])];
  for (int j = 0; j < n; ++j) columns[j + 1] += columns[j];
  std::copy(columns.begin(), columns.end() - 1, next.begin());
  for (std::size_t e = 0; e < matrix.values.size(); ++e) {
    const int i = inverse[matrix.rows[e] - 1], j = inverse[matrix.columns[e] - 1];
    const int slot = next[std::max(i, j)]++;
    rows[slot] = std::min(i, j);
    values[slot] = matrix.values[e];
  }
  std::vector<int> factor_columns(n + 1), parents(n), counts(n), factor_rows, pattern(n), flags(n);
  ldl_symbolic(n, columns.data(), rows.data(), factor_columns.data(), parents.data(), counts.data(), flags.data(),
               nullptr, nullptr);
  factor_rows.resize(std::max(1, factor_columns[n]));
  std::vector<double> factor_values(factor_rows.size()), pivots(n), work(n);
  if (ldl_numeric(n, columns.data(), rows.data(), values.data(), factor_columns.data(), parents.data(), counts.data(),
                  factor_rows.data(), factor_values.data(), pivots.data(), work.data(), pattern.data(), flags.data(),
                  nullptr, nullptr) < n)
    return std::nullopt;
  negative_pivots = 0;
  for (double pivot : pivots) negative_pivots += pivot < 0.0;
  Eigen::VectorXd solution = rhs;
  ldl_perm(n, work.data(), solution.data(), order.data());
  ldl_lsolve(n, work.data(), factor_columns.data(), factor_rows.data(), factor_values.data());
  ldl_dsolve(n, work.data(), pivots.data());
  ldl_ltsolve(n, work.data(), factor_columns.data(), factor_rows.data(), factor_values.data());
  ldl_permt(n, solution.data(), work.data(), order.data());
  return solution;
}

TEST(KktLdlSolver, FactorsAreSuiteSparseLdlsBitForBit) {
  // The factorization reads each row's pattern from its analysis instead of tracing it through the elimination
  // tree again; its operations and their order are ldl_numeric's, so every solution and every zero pivot must be
  // the same. Random indefinite systems, with and without zero diagonals, refactorized with new values.
  std::mt19937_64 rng(20261221);
  int compared = 0, singular = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int variables = 2 + static_cast<int>(rng() % 40);
    const int constraints = 1 + static_cast<int>(rng() % variables);
    Triplets matrix = random_kkt(rng, variables, constraints, trial % 3 == 0, trial % 4 == 0, 8.0);
    const KktConstraintRowsHint hint(constraints);
    Ma27Session session;
    ASSERT_EQ(session.analyse(matrix), 0);
    for (int round = 0; round < 3; ++round) {
      if (round > 0)
        for (double& value : matrix.values) value *= std::uniform_real_distribution<double>(0.5, 2.0)(rng);
      const int flag = session.factorize(matrix);
      ASSERT_TRUE(flag == 0 || flag == 3) << "flag " << flag;
      Eigen::VectorXd rhs(matrix.n);
      for (int i = 0; i < matrix.n; ++i) rhs[i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
      int negative_pivots = -1;
      const std::optional<Eigen::VectorXd> expected = suitesparse_solution(matrix, session.iw, rhs, negative_pivots);
      ASSERT_EQ(flag == 0, expected.has_value()) << "trial " << trial << ", round " << round;
      if (flag != 0) {
        ++singular;
        continue;
      }
      EXPECT_EQ(session.info[14], negative_pivots);
      const Eigen::VectorXd solution = session.solve(rhs);
      for (int i = 0; i < matrix.n; ++i)
        ASSERT_EQ(solution[i], (*expected)[i]) << "trial " << trial << ", round " << round << ", row " << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, 400);  // 540 for this seed, and 360 singular in both
  EXPECT_GT(singular, 0);
  std::printf("compared %d factorizations bit for bit, %d singular in both\n", compared, singular);
}

TEST(KktLdlSolver, ASystemOfTheLastPatternReusesItsOrderingAndGivesAFreshThreadsFactorsBitForBit) {
  // A second solve of the same shape (its own hint, its own session, new values) takes the ordering and analysis
  // kept from the first instead of computing them again; its solutions are those of a thread that never saw the
  // first system. Another pattern, or the same one under another hint, is analysed afresh.
  std::mt19937_64 rng(11);
  const int variables = 30, constraints = 12;
  const Triplets first = random_kkt(rng, variables, constraints, true, false, 4.0);
  Triplets second = first;
  for (double& value : second.values) value *= std::uniform_real_distribution<double>(0.5, 2.0)(rng);
  const Triplets other = random_kkt(rng, variables, constraints, true, false, 4.0);
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(variables + constraints, -1.0, 2.0);
  const auto solution_of = [&](const Triplets& matrix, int hinted_rows) -> std::optional<Eigen::VectorXd> {
    const KktConstraintRowsHint hint(hinted_rows);
    Ma27Session session;
    if (session.analyse(matrix) != 0 || session.factorize(matrix) != 0) return std::nullopt;
    return session.solve(rhs);
  };
  std::optional<Eigen::VectorXd> fresh;
  std::thread([&] { fresh = solution_of(second, constraints); }).join();
  ASSERT_TRUE(fresh.has_value());
  std::thread([&] {
    ASSERT_TRUE(solution_of(first, constraints).has_value());
    const long long orderings = kkt_ldl_orderings();
    const std::optional<Eigen::VectorXd> reused = solution_of(second, constraints);
    EXPECT_EQ(kkt_ldl_orderings(), orderings) << "the second system of the same pattern was ordered again";
    ASSERT_TRUE(reused.has_value());
    for (int i = 0; i < second.n; ++i) ASSERT_EQ((*reused)[i], (*fresh)[i]) << "row " << i;
    solution_of(second, constraints - 1);
    EXPECT_EQ(kkt_ldl_orderings(), orderings + 1) << "another hint needs its own analysis";
    solution_of(other, constraints);
    EXPECT_EQ(kkt_ldl_orderings(), orderings + 2) << "another pattern needs its own analysis";
  }).join();
}

TEST(KktLdlSolver, TwoAlternatingPatternsKeepTheirOrderingsAndGiveAFreshThreadsFactorsBitForBit) {
  // spline-opt's two runs alternate between two KKT patterns in a process that solves repeatedly: each pattern is
  // ordered once (a single kept system was evicted by the other run's every time), and its solutions are those of a
  // thread that never saw either system.
  std::mt19937_64 rng(12);
  const int variables = 30, constraints = 12;
  const Triplets first = random_kkt(rng, variables, constraints, true, false, 4.0);
  const Triplets second = random_kkt(rng, variables + 3, constraints + 1, true, false, 4.0);
  const auto rhs_of = [](const Triplets& matrix) { return Eigen::VectorXd::LinSpaced(matrix.n, -1.0, 2.0); };
  const auto solution_of = [&](const Triplets& matrix, int hinted_rows) -> std::optional<Eigen::VectorXd> {
    const KktConstraintRowsHint hint(hinted_rows);
    Ma27Session session;
    if (session.analyse(matrix) != 0 || session.factorize(matrix) != 0) return std::nullopt;
    return session.solve(rhs_of(matrix));
  };
  std::optional<Eigen::VectorXd> fresh_first, fresh_second;
  std::thread([&] { fresh_first = solution_of(first, constraints); }).join();
  std::thread([&] { fresh_second = solution_of(second, constraints + 1); }).join();
  ASSERT_TRUE(fresh_first.has_value() && fresh_second.has_value());
  std::thread([&] {
    const long long before = kkt_ldl_orderings();
    for (int round = 0; round < 3; ++round) {
      const std::optional<Eigen::VectorXd> a = solution_of(first, constraints);
      const std::optional<Eigen::VectorXd> b = solution_of(second, constraints + 1);
      ASSERT_TRUE(a.has_value() && b.has_value());
      for (int i = 0; i < first.n; ++i) ASSERT_EQ((*a)[i], (*fresh_first)[i]) << "round " << round << ", row " << i;
      for (int i = 0; i < second.n; ++i) ASSERT_EQ((*b)[i], (*fresh_second)[i]) << "round " << round << ", row " << i;
    }
    EXPECT_EQ(kkt_ldl_orderings(), before + 2) << "an alternating pattern was ordered again";
  }).join();
}

TEST(KktLdlSolver, ASecondSolveOfAPatternReusesTheAnalysesOfItsDelayedRowsBitForBit) {
  // A solve (a hint and a session) factorizes a matrix whose zero diagonals delay rows beyond the constraint rows and
  // its regularized twin, alternately; a second solve of the same pattern on the same thread needs the same analyses
  // again and copies them from the kept system instead of computing them (spline-opt's repeated solves), with the
  // solutions of threads that never saw the pattern.
  const int variables = 20, constraints = 8;
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(variables + constraints, -1.0, 2.0);
  const auto solution_of = [&](const Triplets& matrix) -> std::optional<Eigen::VectorXd> {
    const KktConstraintRowsHint hint(constraints);
    Ma27Session session;
    if (session.analyse(matrix) != 0 || session.factorize(matrix) != 0) return std::nullopt;
    return session.solve(rhs);
  };
  const auto fresh_solution_of = [&](const Triplets& matrix) {
    std::optional<Eigen::VectorXd> solution;
    std::thread([&] { solution = solution_of(matrix); }).join();
    return solution;
  };
  std::mt19937_64 rng(7);
  Triplets plain, filled;
  std::optional<Eigen::VectorXd> plain_solution, filled_solution;
  for (int draw = 0; draw < 200 && !(plain_solution && filled_solution); ++draw) {
    plain = random_kkt(rng, variables, constraints, false, false, 4.0);
    filled = regularized(plain, variables, 1e-4);
    bool zero_diagonal = false;
    for (int i = 0; i < variables; ++i) zero_diagonal = zero_diagonal || plain.dense()(i, i) == 0.0;
    if (!zero_diagonal) continue;
    plain_solution = fresh_solution_of(plain);
    filled_solution = fresh_solution_of(filled);
  }
  ASSERT_TRUE(plain_solution && filled_solution);
  std::thread([&] {
    std::vector<long long> analyses;
    for (int solve = 0; solve < 2; ++solve) {
      const long long before = kkt_ldl_analyses();
      const KktConstraintRowsHint hint(constraints);
      Ma27Session session;
      ASSERT_EQ(session.analyse(plain), 0);
      for (int round = 0; round < 4; ++round) {
        const bool with_delta = round % 2 == 1;
        ASSERT_EQ(session.factorize(with_delta ? filled : plain), 0) << "solve " << solve << ", round " << round;
        const Eigen::VectorXd solution = session.solve(rhs);
        for (int i = 0; i < plain.n; ++i)
          ASSERT_EQ(solution[i], (with_delta ? *filled_solution : *plain_solution)[i])
              << "solve " << solve << ", round " << round << ", row " << i;
      }
      analyses.push_back(kkt_ldl_analyses() - before);
    }
    EXPECT_GE(analyses[0], 1) << "the zero diagonals delay rows: an analysis of its own";
    EXPECT_EQ(analyses[1], 0) << "the second solve computed analyses again";
  }).join();
}

TEST(KktLdlSolver, TooLittleSpaceIsReportedWithTheSizeNeeded) {
  std::mt19937_64 rng(11);
  const Triplets matrix = random_kkt(rng, 12, 5, true, false, 4.0);
  const KktConstraintRowsHint hint(5);
  Ma27Session session;
  ASSERT_EQ(session.analyse(matrix), 0);
  const auto factorize_once = [&] {
    std::copy(matrix.values.begin(), matrix.values.end(), session.a.begin());
    int a_size = static_cast<int>(session.a.size()), iw_size = static_cast<int>(session.iw.size());
    kkt_ldl_ma27::factorize(&session.n, &session.nz, matrix.rows.data(), matrix.columns.data(), session.a.data(),
                            &a_size, session.iw.data(), &iw_size, session.keep.data(), &session.steps,
                            &session.work_size, session.iw1.data(), session.icntl, session.cntl, session.info);
    return session.info[0];
  };
  const std::size_t integers = session.iw.size(), reals = session.a.size();
  session.iw.assign(integers / 2, 0);
  ASSERT_EQ(factorize_once(), -3);
  session.iw.assign(static_cast<std::size_t>(session.info[1]), 0);
  session.a.assign(std::max<std::size_t>(matrix.values.size(), reals / 2), 0.0);
  ASSERT_EQ(factorize_once(), -4);
  session.a.assign(static_cast<std::size_t>(session.info[1]), 0.0);
  ASSERT_EQ(factorize_once(), 0);
  const Eigen::MatrixXd dense = matrix.dense();
  const Eigen::VectorXd rhs = Eigen::VectorXd::Ones(matrix.n);
  EXPECT_LT((dense * session.solve(rhs) - rhs).norm(), 1e-8 * dense.norm());
}

TEST(KktLdlSolver, BadDimensionsAndIndicesAreRefusedByTheAnalysis) {
  Triplets matrix;
  matrix.n = 2;
  matrix.add(0, 0, 1.0);
  matrix.rows.push_back(3);  // out of range
  matrix.columns.push_back(1);
  matrix.values.push_back(1.0);
  Ma27Session session;
  EXPECT_EQ(session.analyse(matrix), 1);
  Triplets empty;
  EXPECT_EQ(session.analyse(empty), -1);
}

}  // namespace
}  // namespace toptraj::detail
