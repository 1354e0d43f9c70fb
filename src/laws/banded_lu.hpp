#pragma once
// Private: LU factorization with partial (row) pivoting of a square banded matrix, as LAPACK's dgbtrf does it
// (Golub & Van Loan, "Matrix Computations", banded systems): with `lower` subdiagonals and `upper` superdiagonals,
// row interchanges widen U to `lower + upper` superdiagonals and L keeps `lower` subdiagonals, so a factorization
// costs O(n lower (lower + upper)) and a solve O(n (2 lower + upper)) per right-hand side. The knot splines of
// spline-opt (laws/knot_spline.hpp) are such systems, with a bandwidth of a few entries at any number of knots.

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace toptraj::detail {

class BandedLu {
 public:
  /// One entry of the matrix; entries at the same position add up. Entries outside the band are an error.
  struct Entry {
    int row = 0, column = 0;
    double value = 0.0;
  };

  /// The factorization of the n x n matrix of `entries`, or nothing when a pivot column is exactly zero
  /// (the matrix is singular) or an entry is not finite.
  static std::optional<BandedLu> factorize(int n, int lower, int upper, const std::vector<Entry>& entries);

  /// Overwrites `right_hand_sides` (n rows, one column per system) with the solutions.
  void solve(Eigen::MatrixXd& right_hand_sides) const;

  int size() const { return n_; }

 private:
  BandedLu(int n, int lower, int upper);
  // Row i holds columns i - lower_ ... i + lower_ + upper_ (the band of U after interchanges).
  double& at(int row, int column) { return band_[static_cast<std::size_t>(row) * width_ + (column - row + lower_)]; }
  double at(int row, int column) const { return band_[static_cast<std::size_t>(row) * width_ + (column - row + lower_)]; }

  int n_, lower_, upper_, width_;
  std::vector<double> band_;
  std::vector<int> pivot_rows_;  ///< step k swapped rows k and pivot_rows_[k]
};

}  // namespace toptraj::detail
