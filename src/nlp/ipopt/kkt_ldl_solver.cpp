#include "nlp/ipopt/kkt_ldl_solver.hpp"

#include <HSLLoader.h>

extern "C" {
#include <amd.h>
#include <ldl.h>
}

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <mutex>
#include <utility>
#include <vector>

namespace toptraj::detail {
namespace {

thread_local int constraint_rows_hint = 0;

// MA27's IFLAG = INFO(1) values that Ipopt distinguishes (HSL's MA27 specification).
constexpr int kSuccess = 0;
constexpr int kDimensionOutOfRange = -1;
constexpr int kEntryCountOutOfRange = -2;
constexpr int kIntegerSpaceTooSmall = -3;  // INFO(2): the size needed
constexpr int kRealSpaceTooSmall = -4;     // INFO(2): the size needed
constexpr int kIndexOutOfRange = 1;
constexpr int kRankDeficient = 3;  // INFO(2): the rank found; Ipopt answers by regularizing
constexpr int kInfoLength = 20;
constexpr int kNegativePivotsInfo = 14;  // INFO(15)
constexpr double kDefaultPivotThreshold = 0.1;  // CNTL(1); accepted and not used: LDL does not pivot

// Where the analysis and the factor live in the caller's arrays: n rows, nz entries given, factor_nonzeros
// below the diagonal of L.
// IW: a header (the solve is given neither nz nor the factor's size), then the analysis (fixed for one ordering):
// the ordering, L's column pointers and row indices, each row's pattern in the order the factorization visits it
// (numeric_factor()), the permuted matrix's pattern and the slot of each given entry in it; then work space.
// A: the caller's values (kept, as MA27 keeps them: Ipopt copies them when it enlarges A), L, D, the permuted
// values, work space.
struct FactorLayout {
  static constexpr std::int64_t header_size = 4;
  static constexpr int magic = 0x4C444C27;  // "LDL'"

  std::int64_t n, nz, factor_nonzeros;

  std::int64_t permutation() const { return header_size; }
  std::int64_t factor_columns() const { return permutation() + n; }
  std::int64_t factor_rows() const { return factor_columns() + n + 1; }
  std::int64_t row_pattern_starts() const { return factor_rows() + factor_nonzeros; }
  std::int64_t row_patterns() const { return row_pattern_starts() + n + 1; }
  std::int64_t matrix_columns() const { return row_patterns() + factor_nonzeros; }
  std::int64_t matrix_rows() const { return matrix_columns() + n + 1; }
  std::int64_t entry_slots() const { return matrix_rows() + nz; }
  std::int64_t analysis_end() const { return entry_slots() + nz; }
  std::int64_t next_slots() const { return analysis_end(); }
  std::int64_t integer_size() const { return next_slots() + n; }

  std::int64_t factor_values() const { return nz; }
  std::int64_t pivots() const { return factor_values() + factor_nonzeros; }
  std::int64_t matrix_values() const { return pivots() + n; }
  std::int64_t value_workspace() const { return matrix_values() + nz; }
  std::int64_t real_size() const { return value_workspace() + n; }
};

// IKEEP (3n, kept by the caller from the analysis on): AMD's ordering; which rows the ordering in IW delays;
// whether IW holds an analysis for those rows (set by a factorization, cleared by the analysis and whenever IW
// is found too small, because the caller then gives a fresh IW); and, for n >= 2, the number the analysis gave
// the system (its analyses are cached under it, below; 0: none).
struct KeepLayout {
  int* keep;
  int n;
  int* fill_reducing_order() const { return keep; }
  int* delayed_rows() const { return keep + n; }
  int& analysis_in_iw() const { return keep[2 * static_cast<std::ptrdiff_t>(n)]; }
  int system() const { return n >= 2 ? keep[2 * static_cast<std::ptrdiff_t>(n) + 1] : 0; }
  void set_system(int number) const {
    if (n >= 2) keep[2 * static_cast<std::ptrdiff_t>(n) + 1] = number;
  }
};

// The pattern of A + A' without the diagonal, by columns, 0-based (duplicates kept: AMD accepts them).
struct SymmetricPattern {
  std::vector<int> columns, rows;
};

SymmetricPattern symmetric_pattern(int n, int nz, const int* rows, const int* columns) {
  SymmetricPattern pattern;
  pattern.columns.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int k = 0; k < nz; ++k) {
    if (rows[k] == columns[k]) continue;
    ++pattern.columns[static_cast<std::size_t>(rows[k])];
    ++pattern.columns[static_cast<std::size_t>(columns[k])];
  }
  for (int j = 0; j < n; ++j) pattern.columns[j + 1] += pattern.columns[j];
  pattern.rows.resize(static_cast<std::size_t>(pattern.columns[n]));
  std::vector<int> next(pattern.columns.begin(), pattern.columns.end() - 1);
  for (int k = 0; k < nz; ++k) {
    if (rows[k] == columns[k]) continue;
    pattern.rows[next[columns[k] - 1]++] = rows[k] - 1;
    pattern.rows[next[rows[k] - 1]++] = columns[k] - 1;
  }
  return pattern;
}

// The ordering to factorize in: AMD's, except that every delayed row (a row whose diagonal is zero) moves to just after the first of its neighbours to be eliminated that is not delayed, or that
// is delayed and has moved itself: that elimination fills its diagonal. Sort keys: 2 x AMD position for
// the rows that stay; a delayed row's key is one more than its neighbour's, or its own if that is later
// (a shortest-path computation from the rows that stay). A delayed row without such a neighbour stays.
void delayed_order(int n, const SymmetricPattern& pattern, const int* fill_reducing_order,
                   const std::vector<char>& delayed, int* order) {
  // Every key is below 3 n: 2 (n - 1) at most for a row that stays, and each delayed row at most one more than
  // the largest key before it. The shortest paths by Dial's algorithm (a bucket per key; an offer never goes to a
  // bucket before the one being emptied), the sort as a counting sort by key with the rows in ascending order
  // within a key: the keys and the order that a priority queue and a sort of (key, row) pairs give.
  const auto size = static_cast<std::size_t>(n);
  const std::size_t key_count = 3 * size;
  std::vector<std::int64_t> own_key(size), key(size);
  for (int k = 0; k < n; ++k) own_key[fill_reducing_order[k]] = 2 * static_cast<std::int64_t>(k);
  std::vector<int> bucket_head(key_count, -1), offered_row, next_offer;
  std::vector<char> settled(size, 0);
  const auto offer_neighbours = [&](int row) {
    for (int p = pattern.columns[row]; p < pattern.columns[row + 1]; ++p) {
      const int neighbour = pattern.rows[p];
      if (delayed[neighbour] && !settled[neighbour]) {
        const auto bucket = static_cast<std::size_t>(std::max(own_key[neighbour], key[row] + 1));
        offered_row.push_back(neighbour);
        next_offer.push_back(bucket_head[bucket]);
        bucket_head[bucket] = static_cast<int>(offered_row.size()) - 1;
      }
    }
  };
  for (int i = 0; i < n; ++i) {
    key[i] = own_key[i];
    if (!delayed[i]) settled[i] = 1;
  }
  for (int i = 0; i < n; ++i)
    if (!delayed[i]) offer_neighbours(i);
  for (std::size_t bucket = 0; bucket < key_count; ++bucket) {
    // Offers made while this bucket is emptied go to later buckets.
    for (int offer = bucket_head[bucket]; offer >= 0; offer = next_offer[offer]) {
      const int row = offered_row[offer];
      if (settled[row]) continue;
      settled[row] = 1;
      key[row] = static_cast<std::int64_t>(bucket);
      offer_neighbours(row);
    }
  }
  std::vector<int> first_of_key(key_count + 1, 0);
  for (int i = 0; i < n; ++i) ++first_of_key[static_cast<std::size_t>(key[i]) + 1];
  for (std::size_t k = 0; k < key_count; ++k) first_of_key[k + 1] += first_of_key[k];
  for (int i = 0; i < n; ++i) order[first_of_key[static_cast<std::size_t>(key[i])]++] = i;
}

// The permuted matrix P A P' as LDL reads it: its upper triangle by columns, one slot per given entry (LDL sums
// duplicates, and an entry given in both triangles lands twice in the same place, as MA27 sums it).
// Fills columns (n + 1), rows (nz) and, per given entry, its slot; counts (n) is work space.
void permuted_upper_pattern(int n, int nz, const int* rows, const int* columns, const int* inverse_order,
                            int* matrix_columns, int* matrix_rows, int* entry_slots, int* counts) {
  std::fill(counts, counts + n, 0);
  for (int k = 0; k < nz; ++k) ++counts[std::max(inverse_order[rows[k] - 1], inverse_order[columns[k] - 1])];
  matrix_columns[0] = 0;
  for (int j = 0; j < n; ++j) {
    matrix_columns[j + 1] = matrix_columns[j] + counts[j];
    counts[j] = matrix_columns[j];
  }
  for (int k = 0; k < nz; ++k) {
    const int row = inverse_order[rows[k] - 1];
    const int column = inverse_order[columns[k] - 1];
    const int slot = counts[std::max(row, column)]++;
    matrix_rows[slot] = std::min(row, column);
    entry_slots[k] = slot;
  }
}

// The given entries that lie on the diagonal of the rows that are not constraint rows (KktConstraintRowsHint:
// those are delayed whatever their diagonal), per system (KeepLayout::system()): a factorization sums only these
// to find the zero diagonals instead of reading every entry (MA27's factorization gets the rows and columns of its
// analysis). Cached per thread for the last few systems, like the analyses below, and emptied with them.
struct DiagonalEntries {
  int system = 0;
  int constraint_rows = 0;        // the hint they were found under: used only under the same one
  std::vector<int> rows, entries;  // the row (from 0) and the index k of each such entry, in the order given
};
constexpr std::size_t kCachedDiagonalEntries = 4;
thread_local std::vector<DiagonalEntries> recent_diagonal_entries;

// The number of rows that are not constraint rows under the current hint.
int unhinted_rows(int n) { return constraint_rows_hint > 0 && constraint_rows_hint < n ? n - constraint_rows_hint : n; }

void remember_diagonal_entries(int system, int n, int nz, const int* rows, const int* columns) {
  DiagonalEntries diagonal{system, constraint_rows_hint, {}, {}};
  const int checked_rows = unhinted_rows(n);
  for (int k = 0; k < nz; ++k)
    if (rows[k] == columns[k] && rows[k] <= checked_rows) {
      diagonal.rows.push_back(rows[k] - 1);
      diagonal.entries.push_back(k);
    }
  if (recent_diagonal_entries.size() >= kCachedDiagonalEntries)
    recent_diagonal_entries.erase(recent_diagonal_entries.begin());
  recent_diagonal_entries.push_back(std::move(diagonal));
}

// The diagonal entries of the system numbered `system` under the current hint, or null when they are not cached.
const DiagonalEntries* diagonal_entries_of(int system) {
  if (system == 0) return nullptr;
  for (const DiagonalEntries& diagonal : recent_diagonal_entries)
    if (diagonal.system == system && diagonal.constraint_rows == constraint_rows_hint) return &diagonal;
  return nullptr;
}

// factorize()'s delayed rows (n flags) and zero_diagonal_rows()'s sums (n), kept between factorizations on this
// thread and freed with the cached analyses.
thread_local std::vector<char> delayed_flags;
thread_local std::vector<double> diagonal_sums;

// The rows not to pivot on before a neighbour, as flags in `delayed` (n): Ipopt's constraint rows
// (KktConstraintRowsHint), whose diagonal is zero or a tiny regularization, and every row whose diagonal is zero
// (a variable that enters the Lagrangian linearly and has no bounds). Without values (at the analysis): the
// constraint rows only. With `diagonal` (diagonal_entries_of()), only its entries are read, in the order given:
// the same sums for the rows it covers, and the others are constraint rows. Delaying rows with a small but nonzero
// diagonal as well (up to 1e-8 or 1e-12 of the row's largest entry) was measured to cost iterations: blend-opt's
// 1,000-waypoint walk 17 -> 29 or 21.
void zero_diagonal_rows(int n, int nz, const int* rows, const int* columns, const double* values,
                        const DiagonalEntries* diagonal, std::vector<char>& delayed) {
  const int checked_rows = unhinted_rows(n);
  delayed.assign(static_cast<std::size_t>(n), 0);
  std::fill(delayed.begin() + checked_rows, delayed.end(), 1);
  if (values == nullptr) return;
  diagonal_sums.assign(static_cast<std::size_t>(n), 0.0);
  double* sums = diagonal_sums.data();
  if (diagonal != nullptr) {
    const int* entry_rows = diagonal->rows.data();
    const int* entries = diagonal->entries.data();
    const std::size_t count = diagonal->entries.size();
    for (std::size_t e = 0; e < count; ++e) sums[entry_rows[e]] += values[entries[e]];
  } else {
    for (int k = 0; k < nz; ++k)
      if (rows[k] == columns[k]) sums[rows[k] - 1] += values[k];
  }
  char* flags = delayed.data();
  for (int i = 0; i < checked_rows; ++i)
    if (sums[i] == 0.0) flags[i] = 1;
}

// The rows of L's row k (k = 0 .. n-1), each in the order in which an up-looking factorization visits them
// (Davis, "Algorithm 849: A concise sparse Cholesky factorization package", 2005, whose ldl_numeric() does so):
// for each entry (i, k) of the permuted matrix's column k, in storage order, the path from i up the
// elimination tree to the first row already visited for row k, leaf first; a path found later goes before the
// paths found earlier (a stack), which makes the order topological. Row k's pattern goes to
// patterns[pattern_starts[k] ..], and L's row indices by columns (ascending) to factor_rows.
void factor_row_patterns(int n, const int* matrix_columns, const int* matrix_rows, const int* parents,
                         const int* factor_columns, int* factor_rows, int* pattern_starts, int* patterns) {
  std::vector<int> visited(static_cast<std::size_t>(n), -1), path(static_cast<std::size_t>(n)),
      stack(static_cast<std::size_t>(n)), next_slot(factor_columns, factor_columns + n);
  int written = 0;
  for (int k = 0; k < n; ++k) {
    pattern_starts[k] = written;
    visited[k] = k;
    int top = n;
    for (int p = matrix_columns[k]; p < matrix_columns[k + 1]; ++p) {
      int length = 0;
      for (int i = matrix_rows[p]; visited[i] != k; i = parents[i]) {
        path[length++] = i;
        visited[i] = k;
      }
      while (length > 0) stack[--top] = path[--length];
    }
    for (; top < n; ++top) {
      patterns[written++] = stack[top];
      factor_rows[next_slot[stack[top]]++] = k;
    }
  }
  pattern_starts[n] = written;
}

// The analysis of one system for one set of delayed rows: IW's analysis part (FactorLayout from permutation()
// to analysis_end()) and the nonzeros below L's diagonal.
struct Analysis {
  int system = 0;  // KeepLayout::system()
  std::vector<char> delayed;
  std::int64_t factor_nonzeros = 0;
  std::vector<int> iw;
};

std::atomic<long long> analyses_computed{0};  // kkt_ldl_analyses()

// The analysis of the ordering `order`: the permuted pattern, the elimination tree and L's column counts
// (SuiteSparse's ldl_symbolic), L's row indices and row patterns.
Analysis analysis_of(int n, int nz, const int* rows, const int* columns, const int* order) {
  analyses_computed.fetch_add(1, std::memory_order_relaxed);
  const auto size = static_cast<std::size_t>(n);
  std::vector<int> inverse_order(size), counts(size), matrix_columns(size + 1), matrix_rows(static_cast<std::size_t>(nz)),
      entry_slots(static_cast<std::size_t>(nz));
  for (int k = 0; k < n; ++k) inverse_order[order[k]] = k;
  permuted_upper_pattern(n, nz, rows, columns, inverse_order.data(), matrix_columns.data(), matrix_rows.data(),
                         entry_slots.data(), counts.data());
  std::vector<int> factor_columns(size + 1), parents(size), column_counts(size), flags(size);
  ldl_symbolic(n, matrix_columns.data(), matrix_rows.data(), factor_columns.data(), parents.data(), column_counts.data(),
               flags.data(), nullptr, nullptr);
  Analysis analysis;
  analysis.factor_nonzeros = factor_columns[size];
  const FactorLayout layout{n, nz, analysis.factor_nonzeros};
  analysis.iw.resize(static_cast<std::size_t>(layout.analysis_end() - layout.permutation()));
  const auto at = [&](std::int64_t offset) { return analysis.iw.data() + (offset - layout.permutation()); };
  std::copy(order, order + n, at(layout.permutation()));
  std::copy(factor_columns.begin(), factor_columns.end(), at(layout.factor_columns()));
  std::copy(matrix_columns.begin(), matrix_columns.end(), at(layout.matrix_columns()));
  std::copy(matrix_rows.begin(), matrix_rows.end(), at(layout.matrix_rows()));
  std::copy(entry_slots.begin(), entry_slots.end(), at(layout.entry_slots()));
  factor_row_patterns(n, matrix_columns.data(), matrix_rows.data(), parents.data(), factor_columns.data(),
                      at(layout.factor_rows()), at(layout.row_pattern_starts()), at(layout.row_patterns()));
  return analysis;
}

// Copies `analysis` into IW laid out for its factor (the caller checked the size).
void copy_into(const Analysis& analysis, const FactorLayout& layout, int* iw) {
  std::copy(analysis.iw.begin(), analysis.iw.end(), iw + layout.permutation());
}

// P A P' = L D L' of the permuted matrix (upper triangle by columns, duplicates summed), row by row: the operations
// of SuiteSparse's ldl_numeric() in its order, so the same factor bit for bit, with each row's pattern read from
// the analysis (factor_row_patterns()) instead of traced through the elimination tree again. Row k solves
// L(0:k-1, 0:k-1) y = A(0:k-1, k) for L(k, :) = y' / D and D(k) = A(k, k) - L(k, :) y. `row_values` (n) is work
// space that a factorization leaves zero where it reads it; `next_slots` (n) work space. Not inlined into
// factorize(): inlined, factorize() took 319 M instead of 303 M instructions in all (callgrind, trapezoid-opt's
// 1,000-waypoint walk).
// Returns the first row whose pivot is zero (the factorization stops there), or n.
[[gnu::noinline]] int numeric_factor(int n, const int* matrix_columns, const int* matrix_rows, const double* matrix_values,
                                     const int* factor_columns, const int* factor_rows, const int* pattern_starts,
                                     const int* patterns, double* factor_values, double* pivots, double* row_values,
                                     int* next_slots) {
  std::copy(factor_columns, factor_columns + n, next_slots);
  for (int k = 0; k < n; ++k) {
    row_values[k] = 0.0;
    for (int p = matrix_columns[k]; p < matrix_columns[k + 1]; ++p) row_values[matrix_rows[p]] += matrix_values[p];
    double pivot = row_values[k];
    row_values[k] = 0.0;
    for (int t = pattern_starts[k]; t < pattern_starts[k + 1]; ++t) {
      const int i = patterns[t];
      const double y = row_values[i];
      row_values[i] = 0.0;
      const int slot = next_slots[i]++;
      for (int p = factor_columns[i]; p < slot; ++p) row_values[factor_rows[p]] -= factor_values[p] * y;
      const double multiplier = y / pivots[i];
      pivot -= multiplier * y;
      factor_values[slot] = multiplier;
    }
    pivots[k] = pivot;
    if (pivot == 0.0) return k;
  }
  return n;
}

// The analyses last computed on this thread, most recent last. Ipopt's regularization fills and empties the zero
// diagonals of variables that enter linearly (spline-opt's extra knots' positions), so the delayed rows of one
// system alternate between a few sets and each change meant a new ordering and symbolic analysis: 34 of 79
// factorizations on spline-opt's 10-waypoint walk. A cached analysis is the one that would be recomputed, so the
// factors are the same bit for bit. Emptied when a KktConstraintRowsHint ends (one Ipopt solve of the adapter).
constexpr std::size_t kCachedAnalyses = 4;
thread_local std::vector<Analysis> recent_analyses;

const Analysis& remembered(Analysis analysis) {
  if (recent_analyses.size() >= kCachedAnalyses) recent_analyses.erase(recent_analyses.begin());
  recent_analyses.push_back(std::move(analysis));
  return recent_analyses.back();
}

// The analysis of the ordering `fill_reducing_order` with `delayed` rows moved (delayed_order()), for no system yet.
Analysis analysis_of_delayed(int n, int nz, const int* rows, const int* columns, const int* fill_reducing_order,
                             const std::vector<char>& delayed, const SymmetricPattern& pattern) {
  std::vector<int> order(static_cast<std::size_t>(n));
  delayed_order(n, pattern, fill_reducing_order, delayed, order.data());
  Analysis analysis = analysis_of(n, nz, rows, columns, order.data());
  analysis.delayed = delayed;
  return analysis;
}

// The last few systems analysed on this thread, kept beyond their solve: a process that solves many problems of one
// shape (trapezoid-opt's, blend-opt's, spline-opt's NLPs of the same joints and waypoints have the same KKT pattern)
// orders and analyses that pattern once instead of once per solve. AMD's ordering and the analysis with only the
// constraint rows delayed depend on nothing but the pattern and the constraint-row hint, so the kept ones are those
// that would be recomputed, and the factors are the same bit for bit. Up to kReusedSystems of them, because one solve
// may alternate between systems: spline-opt's two runs (conservative, exact) have two patterns, so with one kept
// system each run evicted the other's and neither was ever reused (AMD and the analyses 6-11 % of a repeated
// 10-waypoint solve's instructions, docs/performance.md, "Session 14"). Kept for systems of at most
// kReusedSystemEntries given entries together, so that at most about 7 MB stay in memory: a 1,000-waypoint, 7-joint
// trapezoid-opt system has 120,809 entries (3.6 MB kept with its analysis), a 10,000-waypoint one 1,209,809 (35 MB:
// not kept). The pattern itself is kept to compare with, entry by entry.
constexpr int kReusedSystemEntries = 1 << 18;
constexpr std::size_t kReusedSystems = 4;
std::atomic<long long> orderings_computed{0};
struct ReusedSystem {
  int n = 0, nz = 0, constraint_rows = 0;
  std::vector<int> rows, columns;  // the entries as given (from 1)
  std::vector<int> fill_reducing_order;
  Analysis analysis;  // with the rows zero_diagonal_rows() delays without values
  int number = 0;     // the number its last analysis gave the system (KeepLayout::system())
  // Analyses for other sets of delayed rows that its factorizations needed (analysis_for()), at most
  // kReusedDelayedAnalyses: Ipopt's regularization makes a solve alternate between a few sets (spline-opt's extra
  // knots' positions), and a repeated solve needs the same ones again.
  std::vector<Analysis> delayed_analyses;
  // The given entries it counts against kReusedSystemEntries: its pattern once per analysis it keeps.
  std::int64_t weight() const { return static_cast<std::int64_t>(nz) * (1 + static_cast<std::int64_t>(delayed_analyses.size())); }
};
constexpr std::size_t kReusedDelayedAnalyses = 4;
thread_local std::vector<ReusedSystem> reused_systems;  // the most recently used last

bool is_same_system(const ReusedSystem& kept, int n, int nz, const int* rows, const int* columns) {
  return kept.n == n && kept.nz == nz && kept.constraint_rows == constraint_rows_hint && nz > 0 &&
         kept.rows.size() == static_cast<std::size_t>(nz) && kept.columns.size() == static_cast<std::size_t>(nz) &&
         kept.fill_reducing_order.size() == static_cast<std::size_t>(n) && std::equal(rows, rows + nz, kept.rows.begin()) &&
         std::equal(columns, columns + nz, kept.columns.begin());
}

// The kept system with this pattern under the current hint, moved to the back as the most recently used; or null.
const ReusedSystem* reused_system_for(int n, int nz, const int* rows, const int* columns) {
  for (auto kept = reused_systems.rbegin(); kept != reused_systems.rend(); ++kept)
    if (is_same_system(*kept, n, nz, rows, columns)) {
      const auto found = std::prev(kept.base());
      std::rotate(found, found + 1, reused_systems.end());
      return &reused_systems.back();
    }
  return nullptr;
}

// Keeps `system` (at most kReusedSystemEntries entries), evicting the least recently used ones to make room.
void keep_reused_system(ReusedSystem system) {
  std::int64_t entries = system.weight();
  for (const ReusedSystem& kept : reused_systems) entries += kept.weight();
  std::size_t evicted = 0;
  while (evicted < reused_systems.size() &&
         (reused_systems.size() - evicted >= kReusedSystems || entries > kReusedSystemEntries))
    entries -= reused_systems[evicted++].weight();
  reused_systems.erase(reused_systems.begin(), reused_systems.begin() + static_cast<std::ptrdiff_t>(evicted));
  reused_systems.push_back(std::move(system));
}

// The kept system whose last analysis gave it the number `system`, or null.
ReusedSystem* reused_system_numbered(int system) {
  if (system == 0) return nullptr;
  for (ReusedSystem& kept : reused_systems)
    if (kept.number == system) return &kept;
  return nullptr;
}

// Keeps a copy of `analysis` with the kept system numbered `system`, if there is one and the entries allow it.
void keep_delayed_analysis(int system, const Analysis& analysis) {
  ReusedSystem* kept = reused_system_numbered(system);
  if (kept == nullptr || kept->delayed_analyses.size() >= kReusedDelayedAnalyses) return;
  std::int64_t entries = kept->nz;
  for (const ReusedSystem& other : reused_systems) entries += other.weight();
  if (entries > kReusedSystemEntries) return;
  kept->delayed_analyses.push_back(analysis);
}

// The analysis of the system numbered `system` (0: none, never found in the cache) with `delayed` rows: cached,
// or computed (and cached); `pattern` is symmetric_pattern()'s, if the caller has it.
const Analysis& analysis_for(int n, int nz, const int* rows, const int* columns, const int* fill_reducing_order,
                             int system, const std::vector<char>& delayed, const SymmetricPattern* pattern = nullptr) {
  if (system != 0)
    for (auto analysis = recent_analyses.begin(); analysis != recent_analyses.end(); ++analysis)
      if (analysis->system == system && analysis->delayed == delayed) {
        std::rotate(analysis, analysis + 1, recent_analyses.end());  // the most recent last
        return recent_analyses.back();
      }
  // One that a kept system of the same pattern needed before (the same pattern, hint, ordering and rows): a copy.
  if (const ReusedSystem* kept = reused_system_numbered(system); kept != nullptr)
    for (const Analysis& analysis : kept->delayed_analyses)
      if (analysis.delayed == delayed) {
        Analysis copy = analysis;
        copy.system = system;
        return remembered(std::move(copy));
      }
  Analysis analysis = analysis_of_delayed(n, nz, rows, columns, fill_reducing_order, delayed,
                                          pattern != nullptr ? *pattern : symmetric_pattern(n, nz, rows, columns));
  analysis.system = system;
  keep_delayed_analysis(system, analysis);
  return remembered(std::move(analysis));
}

// A new number for a system being analysed (never 0).
int next_system_number() {
  static std::atomic<int> last{0};
  int number = ++last;
  while (number == 0) number = ++last;
  return number;
}

void clear_info(int* info) { std::fill(info, info + kInfoLength, 0); }

}  // namespace

namespace kkt_ldl_ma27 {

// MA27ID: default controls.
void defaults(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = kDefaultPivotThreshold;
}

// MA27AD: AMD's ordering of the pattern of A + A', kept in IKEEP; INFO(5) and INFO(6): the space a factorization
// with the constraint rows delayed needs (more is asked for if the values delay other rows).
void analyse(int* n_in, int* nz_in, const int* rows, const int* columns, int*, int*, int* keep, int*,
                int* nsteps, int*, int*, double*, int* info, double* operations) {
  clear_info(info);
  const int n = *n_in;
  const int nz = *nz_in;
  if (n < 1) {
    info[0] = kDimensionOutOfRange;
    return;
  }
  if (nz < 0) {
    info[0] = kEntryCountOutOfRange;
    return;
  }
  for (int k = 0; k < nz; ++k) {
    if (rows[k] < 1 || rows[k] > n || columns[k] < 1 || columns[k] > n) {
      info[0] = kIndexOutOfRange;
      return;
    }
  }
  const KeepLayout kept{keep, n};
  try {
    const ReusedSystem* reused = reused_system_for(n, nz, rows, columns);
    ReusedSystem fresh;
    if (reused != nullptr) {
      std::copy(reused->fill_reducing_order.begin(), reused->fill_reducing_order.end(), kept.fill_reducing_order());
    } else {
      const SymmetricPattern pattern = symmetric_pattern(n, nz, rows, columns);
      double amd_info[AMD_INFO];
      const int ordered = amd_order(n, pattern.columns.data(), pattern.rows.data(), kept.fill_reducing_order(),
                                    nullptr, amd_info);
      orderings_computed.fetch_add(1, std::memory_order_relaxed);
      if (ordered != AMD_OK && ordered != AMD_OK_BUT_JUMBLED) {
        info[0] = kRealSpaceTooSmall;
        return;
      }
      fresh.fill_reducing_order.assign(kept.fill_reducing_order(), kept.fill_reducing_order() + n);
      std::vector<char> delayed;
      zero_diagonal_rows(n, nz, rows, columns, nullptr, nullptr, delayed);
      fresh.analysis = analysis_of_delayed(n, nz, rows, columns, kept.fill_reducing_order(), delayed, pattern);
    }
    kept.set_system(next_system_number());
    if (reused != nullptr) reused_systems.back().number = kept.system();  // reused_system_for() moved it there
    fresh.number = kept.system();
    remember_diagonal_entries(kept.system(), n, nz, rows, columns);
    // A system too large to keep gives its analysis away instead of a copy.
    Analysis numbered;
    if (reused != nullptr) numbered = reused->analysis;
    else if (nz <= kReusedSystemEntries) numbered = fresh.analysis;
    else numbered = std::move(fresh.analysis);
    numbered.system = kept.system();
    const Analysis& analysis = remembered(std::move(numbered));
    if (reused == nullptr && nz <= kReusedSystemEntries) {
      fresh.n = n;
      fresh.nz = nz;
      fresh.constraint_rows = constraint_rows_hint;
      fresh.rows.assign(rows, rows + nz);
      fresh.columns.assign(columns, columns + nz);
      keep_reused_system(std::move(fresh));
    }
    const FactorLayout layout{n, nz, analysis.factor_nonzeros};
    if (layout.integer_size() > INT_MAX || layout.real_size() > INT_MAX) {
      info[0] = kRealSpaceTooSmall;
      return;
    }
    kept.analysis_in_iw() = 0;
    info[4] = static_cast<int>(layout.real_size());
    info[5] = static_cast<int>(layout.integer_size());
    *operations = static_cast<double>(layout.factor_nonzeros);
    *nsteps = 1;
    info[0] = kSuccess;
  } catch (...) {  // std::bad_alloc: Ipopt reports the error
    info[0] = kRealSpaceTooSmall;
  }
}

// MA27BD: P A P' = L D L'. INFO(15): the number of negative pivots; MAXFRT: the work space the solve needs (n).
void factorize(int* n_in, int* nz_in, const int* rows, const int* columns, double* a, int* a_size, int* iw,
                int* iw_size, int* keep, int*, int* work_size, int*, int*, double*, int* info) {
  clear_info(info);
  const int n = *n_in;
  const int nz = *nz_in;
  const KeepLayout kept{keep, n};
  try {
    // The ordering: kept from the last factorization unless other rows must be delayed now.
    std::vector<char>& delayed = delayed_flags;
    zero_diagonal_rows(n, nz, rows, columns, a, diagonal_entries_of(kept.system()), delayed);
    const bool reuse = kept.analysis_in_iw() == 1 && iw[0] == FactorLayout::magic && iw[1] == n && iw[2] == nz &&
                       std::equal(delayed.begin(), delayed.end(), kept.delayed_rows(),
                                  [](char flag, int kept_flag) { return flag == kept_flag; });
    if (!reuse) {
      kept.analysis_in_iw() = 0;
      const Analysis& analysis =
          analysis_for(n, nz, rows, columns, kept.fill_reducing_order(), kept.system(), delayed);
      const FactorLayout layout{n, nz, analysis.factor_nonzeros};
      if (layout.integer_size() > *iw_size) {
        info[0] = kIntegerSpaceTooSmall;
        info[1] = static_cast<int>(std::min<std::int64_t>(layout.integer_size(), INT_MAX));
        return;
      }
      if (layout.real_size() > *a_size) {
        info[0] = kRealSpaceTooSmall;
        info[1] = static_cast<int>(std::min<std::int64_t>(layout.real_size(), INT_MAX));
        return;
      }
      copy_into(analysis, layout, iw);
      iw[0] = FactorLayout::magic;
      iw[1] = n;
      iw[2] = nz;
      iw[3] = static_cast<int>(layout.factor_nonzeros);
      std::copy(delayed.begin(), delayed.end(), kept.delayed_rows());
      kept.analysis_in_iw() = 1;
    }
  } catch (...) {  // std::bad_alloc
    kept.analysis_in_iw() = 0;
    info[0] = kRealSpaceTooSmall;
    info[1] = *a_size;
    return;
  }

  const FactorLayout layout{n, nz, iw[3]};
  const int* entry_slots = iw + layout.entry_slots();
  double* matrix_values = a + layout.matrix_values();
  for (int k = 0; k < nz; ++k) matrix_values[entry_slots[k]] = a[k];
  double* pivots = a + layout.pivots();
  const int nonzero_pivots =
      numeric_factor(n, iw + layout.matrix_columns(), iw + layout.matrix_rows(), matrix_values,
                     iw + layout.factor_columns(), iw + layout.factor_rows(), iw + layout.row_pattern_starts(),
                     iw + layout.row_patterns(), a + layout.factor_values(), pivots, a + layout.value_workspace(),
                     iw + layout.next_slots());
  if (nonzero_pivots < n) {
    info[0] = kRankDeficient;
    info[1] = nonzero_pivots;
    return;
  }
  int negative_pivots = 0;
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(pivots[j])) {
      info[0] = kRankDeficient;
      info[1] = j;
      return;
    }
    negative_pivots += pivots[j] < 0.0;
  }
  info[kNegativePivotsInfo] = negative_pivots;
  info[8] = static_cast<int>(layout.factor_nonzeros + n);
  info[9] = static_cast<int>(layout.integer_size());
  *work_size = n;
  info[0] = kSuccess;
}

// MA27CD: solves A x = b in place of the right-hand side; W (MAXFRT = n) is work space.
void solve(int*, double* a, int*, int* iw, int*, double* work, int*, double* rhs, int*, int*, int*, double*) {
  const FactorLayout layout{iw[1], iw[2], iw[3]};
  const int n = iw[1];
  int* order = iw + layout.permutation();
  int* factor_columns = iw + layout.factor_columns();
  int* factor_rows = iw + layout.factor_rows();
  const double* factor_values = a + layout.factor_values();
  const double* pivots = a + layout.pivots();
  // SuiteSparse's ldl_perm, ldl_lsolve, ldl_dsolve, ldl_ltsolve and ldl_permt in two passes: the same operations
  // on each value in the same order (a value is divided by its pivot once L's columns before it have been
  // applied, and written back once L' has), so the same solution bit for bit.
  for (int k = 0; k < n; ++k) work[k] = rhs[order[k]];
  for (int j = 0; j < n; ++j) {
    const double x = work[j];
    for (int p = factor_columns[j]; p < factor_columns[j + 1]; ++p) work[factor_rows[p]] -= factor_values[p] * x;
    work[j] = x / pivots[j];
  }
  for (int j = n - 1; j >= 0; --j) {
    double x = work[j];
    for (int p = factor_columns[j]; p < factor_columns[j + 1]; ++p) x -= factor_values[p] * work[factor_rows[p]];
    work[j] = x;
    rhs[order[j]] = x;
  }
}

}  // namespace kkt_ldl_ma27

long long kkt_ldl_analyses() { return analyses_computed.load(std::memory_order_relaxed); }

long long kkt_ldl_orderings() { return orderings_computed.load(std::memory_order_relaxed); }

void install_kkt_ldl_solver() {
  static std::once_flag installed;
  std::call_once(installed, [] {
    // A process that has loaded HSL's own MA27 into Ipopt keeps it (it pivots, so it serves as well).
    if (LSL_isMA27available() == 0)
      LSL_setMA27(kkt_ldl_ma27::analyse, kkt_ldl_ma27::factorize, kkt_ldl_ma27::solve, kkt_ldl_ma27::defaults);
  });
}

KktConstraintRowsHint::KktConstraintRowsHint(int constraint_count) : previous_(constraint_rows_hint) {
  constraint_rows_hint = constraint_count;
}

KktConstraintRowsHint::~KktConstraintRowsHint() {
  constraint_rows_hint = previous_;
  // The cached analyses serve the solve that ends here; a large system's would otherwise stay in memory.
  std::vector<Analysis>().swap(recent_analyses);
  std::vector<DiagonalEntries>().swap(recent_diagonal_entries);
  std::vector<double>().swap(diagonal_sums);
  std::vector<char>().swap(delayed_flags);
}

}  // namespace toptraj::detail
