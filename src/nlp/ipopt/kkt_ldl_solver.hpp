#pragma once
// Private: Ipopt's linear systems (its augmented KKT systems) factorized by SuiteSparse instead of MUMPS.
//
// Debian's Ipopt 3.11 has MUMPS built in and no interface for another solver except HSL's, whose routines it
// looks up at run time: HSLLoader.h's LSL_setMA27 hands it the four routines of MA27 as function pointers. MUMPS
// is made for large fronts; on these banded systems (a few hundred to a few hundred thousand rows, fronts of
// ten to thirty) its fixed cost per factorization is most of an iteration's time. kkt_ldl_solver.cpp
// implements MA27's calling convention (HSL's MA27 specification: analyse, factorize, solve; INFO(15) the
// number of negative pivots, which Ipopt's inertia correction reads) with SuiteSparse's AMD ordering and LDL's
// symbolic analysis and solves; the numeric factorization is LDL's (the same operations in the same order) with
// each row's pattern kept from the analysis instead of traced again on every factorization. Like MA27 it keeps its analysis in IKEEP and its factor in the caller's arrays A and IW, so any
// number of systems may be factorized at once; its only state of its own is a per-thread cache of the last few
// analyses (an ordering and symbolic factorization for one system and one set of delayed rows, below), and the
// last few systems' patterns, orderings and analyses, kept beyond their solves for the next system of one of those
// patterns.
//
// LDL does not pivot; the ordering is AMD's. A row with a zero diagonal (Ipopt's constraint rows, see
// KktConstraintRowsHint, and variables that enter linearly without bounds) that AMD would eliminate before all
// of its neighbours moves to just after the first of them, whose elimination fills that diagonal; the
// analysis is redone only when the set of such rows changes, and taken from the cache when that set is one
// of the last few the system had. The pivots follow Sylvester's law of inertia, so
// the number of negative ones is the matrix's, as Ipopt's inertia correction requires, unless rounding flips
// a tiny one. A zero or non-finite pivot is reported as singularity, which Ipopt answers by regularizing.
// MA27's pivot threshold CNTL(1) is accepted and not used. Accuracy is not guaranteed on these
// ill-conditioned systems: Ipopt's residual test after iterative refinement sees a bad solve, and the adapter
// (ipopt_backend.cpp) retries a run that did not converge with MUMPS.

namespace toptraj::detail {

/// Gives Ipopt these routines in place of MA27 (once per process, unless HSL's MA27 is loaded already);
/// afterwards Ipopt's option linear_solver=ma27 selects them, for every Ipopt user in the process (one that
/// loads HSL's library later still gets these for MA27).
void install_kkt_ldl_solver();

/// How many fill-reducing orderings (AMD) the analyses of this process have computed: a system whose pattern was the
/// last one analysed on its thread reuses that ordering and analysis (tests: the reuse works).
long long kkt_ldl_orderings();
/// How many symbolic analyses (an ordering's elimination tree and factor pattern, for one set of delayed rows) the
/// factorizations of this process have computed: one that a kept system needed before is copied instead (tests).
long long kkt_ldl_analyses();

/// The four routines in MA27's calling convention (Fortran: every argument by pointer, indices from 1), as
/// Ipopt calls them; declared here for the tests.
namespace kkt_ldl_ma27 {
void defaults(int* icntl, double* cntl);
void analyse(int* n, int* nz, const int* rows, const int* columns, int* iw, int* iw_size, int* keep, int* iw1,
             int* nsteps, int* iflag, int* icntl, double* cntl, int* info, double* operations);
void factorize(int* n, int* nz, const int* rows, const int* columns, double* a, int* a_size, int* iw, int* iw_size,
               int* keep, int* nsteps, int* work_size, int* iw1, int* icntl, double* cntl, int* info);
void solve(int* n, double* a, int* a_size, int* iw, int* iw_size, double* work, int* work_size, double* rhs,
           int* iw1, int* nsteps, int* icntl, double* cntl);
}  // namespace kkt_ldl_ma27

/// While one exists on a thread, systems analysed on that thread take their last `constraint_count` rows for
/// constraint rows (and when it ends, the thread's cached analyses are freed, but for the last few systems', kept for a
/// system of the same pattern if it is small enough, kkt_ldl_solver.cpp): Ipopt's augmented systems order their rows as variables, slacks, equality and inequality
/// constraints, in the original problem and in the restoration phase. Without one, the ordering is AMD's
/// alone, which may meet a zero pivot and then relies on Ipopt's regularization.
class KktConstraintRowsHint {
 public:
  explicit KktConstraintRowsHint(int constraint_count);
  ~KktConstraintRowsHint();
  KktConstraintRowsHint(const KktConstraintRowsHint&) = delete;
  KktConstraintRowsHint& operator=(const KktConstraintRowsHint&) = delete;

 private:
  int previous_;
};

}  // namespace toptraj::detail
