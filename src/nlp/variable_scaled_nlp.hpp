#pragma once
// A SparseNlp seen in rescaled variables y = x / scale (one positive factor per variable), with exact
// derivatives by the chain rule: gradient s_i df/dx_i, Jacobian J_rc s_c, Hessian H_rc s_r s_c. Used where
// some variables are naturally orders of magnitude smaller than the rest (blend-opt's corners at tolerances
// far below the segment lengths, docs/blend-opt.md), so that the solver sees them all near 1.

#include <memory>
#include <span>
#include <vector>

#include "nlp/sparse_nlp.hpp"

namespace toptraj {

/// `inner` in the variables y = x / scales.
class VariableScaledNlp final : public SparseNlp {
 public:
  /// Throws std::invalid_argument unless there is one finite scale > 0 per variable of `inner`.
  VariableScaledNlp(std::unique_ptr<SparseNlp> inner, std::vector<double> scales);

  const SparseNlp& inner() const { return *inner_; }
  /// y = x / scales, and back.
  std::vector<double> scaled(std::span<const double> x) const;
  std::vector<double> unscaled(std::span<const double> y) const;

  int variable_count() const override { return inner_->variable_count(); }
  int constraint_count() const override { return inner_->constraint_count(); }
  void variable_bounds(std::span<double> lower, std::span<double> upper) const override;
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override {
    inner_->constraint_bounds(lower, upper);
  }
  double objective(std::span<const double> y) const override;
  void objective_gradient(std::span<const double> y, std::span<double> gradient) const override;
  void constraints(std::span<const double> y, std::span<double> values) const override;
  int jacobian_nonzero_count() const override { return inner_->jacobian_nonzero_count(); }
  void jacobian_structure(std::span<int> rows, std::span<int> columns) const override;
  void jacobian_values(std::span<const double> y, std::span<double> values) const override;
  int hessian_nonzero_count() const override { return inner_->hessian_nonzero_count(); }
  void hessian_structure(std::span<int> rows, std::span<int> columns) const override;
  void hessian_values(std::span<const double> y, double objective_factor, std::span<const double> multipliers,
                      std::span<double> values) const override;

 private:
  std::unique_ptr<SparseNlp> inner_;
  std::vector<double> scales_;
  std::vector<int> jacobian_columns_;
  std::vector<int> hessian_rows_, hessian_columns_;
};

}  // namespace toptraj
