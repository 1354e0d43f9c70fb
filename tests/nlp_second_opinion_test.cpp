// The second opinion of NlpSolver::automatic (methods/nlp_method.hpp): where Ipopt's run ends without the method's
// own answer, SLSQP runs from the same warm start, and its converged answer is the method's. Soak problems on which
// Ipopt alone falls back.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "soak/soak_problems.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

struct FallbackOfIpopt {
  std::uint64_t seed;
  std::int64_t index;
  const char* method;
};

// Ipopt alone (NlpSolver::ipopt) falls back on these, measured on main at 79f2974: seed 10 2761 (blend-opt,
// near-collinear, 4 joints, 23 waypoints, tolerance 1.5e-8) at a local optimum 1.2 % longer than the warm start
// after 2,627 iterations; seed 8 1467 and 3177 (trapezoid-opt, near-repeated, one joint, copies farther apart than
// the tolerance) at the iteration limit (9,505 iterations) and with Infeasible_Problem_Detected (9,565). Those runs
// take seconds each, so they are not repeated here: under the automatic choice the answer is SLSQP's, which
// automatic does not take first on these (it does only from a near-optimal start, which they do not have).
TEST(NlpSecondOpinion, SlsqpAnswersWhereIpoptFallsBack) {
  // Soak problem 8/1467 (trapezoid-opt, Ipopt's iteration limit) was a case until session 12: from the raised start
  // Ipopt answers it itself, with SLSQP's answer (1.31504 s; docs/performance.md, "Session 12"); so does 8/3177
  // (Infeasible_Problem_Detected before) since session 13's barrier options: 0.592364 s (SLSQP's: 0.59236 s), in 440 Ipopt
  // iterations (docs/performance.md, "Session 13").
  const std::vector<FallbackOfIpopt> cases = {{10, 2761, "blend-opt"}};
  for (const FallbackOfIpopt& c : cases) {
    const std::string context = std::string(c.method) + " on soak problem " + std::to_string(c.seed) + "/" + std::to_string(c.index);
    const Problem problem = soak::draw_soak_problem(c.seed, c.index).problem;
    SolveOptions options;
    options.max_solve_time = 300.0;  // whatever the machine's load
    const SolveResult result = solve(problem, c.method, options);
    EXPECT_EQ(result.termination, Termination::success) << context << ": " << result.status;
    EXPECT_EQ(result.nlp.solver, "nlopt") << context << ": " << result.trajectory.duration() << " s, " << result.nlp.iterations << " iterations, start " << result.nlp.warm_start_duration;
    EXPECT_TRUE(result.check.passes(problem)) << context;
    EXPECT_LT(result.trajectory.duration(), result.nlp.warm_start_duration) << context;
  }
}

}  // namespace
}  // namespace toptraj
