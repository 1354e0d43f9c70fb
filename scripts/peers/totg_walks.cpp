// Times Kunz & Stilman's time-optimal trajectory generation (TOTG) on toptraj's seeded arm walks, for the
// side-by-side figures of docs/performance.md ("Against TOTG"). Not part of the build: TOTG is not in this
// repository. Build it against a checkout of github.com/tobiaskunz/trajectories (measured: 8fd7a4b):
//   g++ -std=c++17 -O3 -DNDEBUG -I/usr/include/eigen3 -I$TOTG scripts/peers/totg_walks.cpp $TOTG/Path.cpp \
//       $TOTG/Trajectory.cpp -o totg_walks
//   ./totg_walks WAYPOINTS [REPETITIONS [TIME_STEP]]   repeated solves in one process
//   ./totg_walks --first WAYPOINTS SEED                 the first solve of a fresh process, one walk
// The walks are bench/arm_walk.hpp's (same generator, seeds 1-7, tolerance 0.05 rad as TOTG's maximum
// deviation); each walk's best of REPETITIONS, then the median over the walks.
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <list>
#include <random>
#include <string>
#include <vector>
#include "Path.h"
#include "Trajectory.h"

static std::list<Eigen::VectorXd> walk(int n, int seed) {
  std::mt19937_64 rng(7000 + n + 100'003ULL * static_cast<unsigned>(seed));
  std::normal_distribution<double> step(0.0, 0.4);
  std::list<Eigen::VectorXd> w;
  Eigen::VectorXd p = Eigen::VectorXd::Zero(7);
  w.push_back(p);
  for (int i = 1; i < n; ++i) {
    for (int j = 0; j < 7; ++j) p[j] += step(rng);
    w.push_back(p);
  }
  return w;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s WAYPOINTS [REPETITIONS [TIME_STEP]] | --first WAYPOINTS SEED\n", argv[0]);
    return 2;
  }
  const bool first_only = std::string(argv[1]) == "--first";
  if (first_only && argc < 4) return 2;
  int n = std::atoi(argv[first_only ? 2 : 1]);
  int reps = !first_only && argc > 2 ? std::atoi(argv[2]) : 3;
  double dt = !first_only && argc > 3 ? std::atof(argv[3]) : 0.001;
  Eigen::VectorXd v(7), a(7);
  v << 1.48, 1.48, 1.74, 1.31, 2.27, 2.36, 2.36;
  a << 15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0;
  if (first_only) {
    const auto w = walk(n, std::atoi(argv[3]));
    auto t0 = std::chrono::steady_clock::now();
    Trajectory trajectory(Path(w, 0.05), v, a, dt);
    auto t1 = std::chrono::steady_clock::now();
    std::printf("first_ms=%.4f valid=%d\n", std::chrono::duration<double, std::milli>(t1 - t0).count(), trajectory.isValid());
    return 0;
  }
  std::vector<double> best_ms;
  for (int seed = 1; seed <= 7; ++seed) {
    auto w = walk(n, seed);
    double best = 1e300, duration = -1;
    bool valid = false;
    for (int r = 0; r < reps; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      Trajectory trajectory(Path(w, 0.05), v, a, dt);
      auto t1 = std::chrono::steady_clock::now();
      best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
      valid = trajectory.isValid();
      duration = trajectory.getDuration();
    }
    best_ms.push_back(best);
    std::printf("n=%d seed=%d best_ms=%.4f duration=%.9f valid=%d\n", n, seed, best, duration, valid);
  }
  std::sort(best_ms.begin(), best_ms.end());
  std::printf("n=%d median_best_ms=%.4f\n", n, best_ms[3]);
}
