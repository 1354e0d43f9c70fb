#include "laws/banded_lu.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace toptraj::detail {

BandedLu::BandedLu(int n, int lower, int upper)
    : n_(n), lower_(lower), upper_(upper), width_(2 * lower + upper + 1),
      band_(static_cast<std::size_t>(n) * static_cast<std::size_t>(2 * lower + upper + 1), 0.0),
      pivot_rows_(static_cast<std::size_t>(n), 0) {}

std::optional<BandedLu> BandedLu::factorize(int n, int lower, int upper, const std::vector<Entry>& entries) {
  if (n < 0 || lower < 0 || upper < 0)
    throw std::invalid_argument("BandedLu: size " + std::to_string(n) + ", bandwidths " + std::to_string(lower) +
                                " and " + std::to_string(upper) + " must be >= 0");
  BandedLu lu(n, lower, upper);
  for (const Entry& entry : entries) {
    const int offset = entry.column - entry.row;
    if (entry.row < 0 || entry.row >= n || entry.column < 0 || entry.column >= n || offset < -lower || offset > upper)
      throw std::invalid_argument("BandedLu: entry (" + std::to_string(entry.row) + ", " + std::to_string(entry.column) +
                                  ") is outside the band of a " + std::to_string(n) + " x " + std::to_string(n) +
                                  " matrix with bandwidths " + std::to_string(lower) + " and " + std::to_string(upper));
    if (!std::isfinite(entry.value)) return std::nullopt;
    lu.at(entry.row, entry.column) += entry.value;
  }
  for (int k = 0; k < n; ++k) {
    const int last_row = std::min(n - 1, k + lower);
    int pivot = k;
    for (int i = k + 1; i <= last_row; ++i)
      if (std::abs(lu.at(i, k)) > std::abs(lu.at(pivot, k))) pivot = i;
    if (!(lu.at(pivot, k) != 0.0)) return std::nullopt;
    // Row k's band reaches column k + lower + upper, as far as any row at or below it can reach before step k.
    const int last_column = std::min(n - 1, k + lower + upper);
    lu.pivot_rows_[static_cast<std::size_t>(k)] = pivot;
    if (pivot != k)
      for (int c = k; c <= last_column; ++c) std::swap(lu.at(k, c), lu.at(pivot, c));
    const double diagonal = lu.at(k, k);
    for (int i = k + 1; i <= last_row; ++i) {
      const double multiplier = lu.at(i, k) / diagonal;
      lu.at(i, k) = multiplier;
      if (multiplier == 0.0) continue;
      for (int c = k + 1; c <= last_column; ++c) lu.at(i, c) -= multiplier * lu.at(k, c);
    }
  }
  return lu;
}

void BandedLu::solve(Eigen::MatrixXd& right_hand_sides) const {
  if (right_hand_sides.rows() != n_)
    throw std::invalid_argument("BandedLu::solve: " + std::to_string(right_hand_sides.rows()) + " rows for a " +
                                std::to_string(n_) + " x " + std::to_string(n_) + " matrix");
  for (Eigen::Index system = 0; system < right_hand_sides.cols(); ++system) {
    double* x = right_hand_sides.col(system).data();
    // L y = P b, with the interchanges in the order they were made.
    for (int k = 0; k < n_; ++k) {
      std::swap(x[k], x[pivot_rows_[static_cast<std::size_t>(k)]]);
      const int last_row = std::min(n_ - 1, k + lower_);
      for (int i = k + 1; i <= last_row; ++i) x[i] -= at(i, k) * x[k];
    }
    // U x = y.
    for (int k = n_ - 1; k >= 0; --k) {
      const int last_column = std::min(n_ - 1, k + lower_ + upper_);
      double sum = x[k];
      for (int c = k + 1; c <= last_column; ++c) sum -= at(k, c) * x[c];
      x[k] = sum / at(k, k);
    }
  }
}

}  // namespace toptraj::detail
