#include "nlp/variable_scaled_nlp.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace toptraj {

VariableScaledNlp::VariableScaledNlp(std::unique_ptr<SparseNlp> inner, std::vector<double> scales)
    : inner_(std::move(inner)), scales_(std::move(scales)) {
  if (!inner_) throw std::invalid_argument("inner: must not be null");
  if (static_cast<int>(scales_.size()) != inner_->variable_count())
    throw std::invalid_argument("scales: expected " + std::to_string(inner_->variable_count()) + " values, got " +
                                std::to_string(scales_.size()));
  for (std::size_t i = 0; i < scales_.size(); ++i)
    if (!std::isfinite(scales_[i]) || !(scales_[i] > 0.0))
      throw std::invalid_argument("scales[" + std::to_string(i) + "]: must be finite and > 0");
  jacobian_columns_.resize(inner_->jacobian_nonzero_count());
  std::vector<int> rows(jacobian_columns_.size());
  inner_->jacobian_structure(rows, jacobian_columns_);
  hessian_rows_.resize(inner_->hessian_nonzero_count());
  hessian_columns_.resize(hessian_rows_.size());
  inner_->hessian_structure(hessian_rows_, hessian_columns_);
}

std::vector<double> VariableScaledNlp::scaled(std::span<const double> x) const {
  std::vector<double> y(x.begin(), x.end());
  for (std::size_t i = 0; i < y.size(); ++i) y[i] /= scales_[i];
  return y;
}

std::vector<double> VariableScaledNlp::unscaled(std::span<const double> y) const {
  std::vector<double> x(y.begin(), y.end());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] *= scales_[i];
  return x;
}

void VariableScaledNlp::variable_bounds(std::span<double> lower, std::span<double> upper) const {
  inner_->variable_bounds(lower, upper);
  for (std::size_t i = 0; i < scales_.size(); ++i) {
    lower[i] /= scales_[i];
    upper[i] /= scales_[i];
  }
}

double VariableScaledNlp::objective(std::span<const double> y) const { return inner_->objective(unscaled(y)); }

void VariableScaledNlp::objective_gradient(std::span<const double> y, std::span<double> gradient) const {
  inner_->objective_gradient(unscaled(y), gradient);
  for (std::size_t i = 0; i < scales_.size(); ++i) gradient[i] *= scales_[i];
}

void VariableScaledNlp::constraints(std::span<const double> y, std::span<double> values) const {
  inner_->constraints(unscaled(y), values);
}

void VariableScaledNlp::jacobian_structure(std::span<int> rows, std::span<int> columns) const {
  inner_->jacobian_structure(rows, columns);
}

void VariableScaledNlp::jacobian_values(std::span<const double> y, std::span<double> values) const {
  inner_->jacobian_values(unscaled(y), values);
  for (std::size_t k = 0; k < jacobian_columns_.size(); ++k) values[k] *= scales_[jacobian_columns_[k]];
}

void VariableScaledNlp::hessian_structure(std::span<int> rows, std::span<int> columns) const {
  inner_->hessian_structure(rows, columns);
}

void VariableScaledNlp::hessian_values(std::span<const double> y, double objective_factor,
                                       std::span<const double> multipliers, std::span<double> values) const {
  inner_->hessian_values(unscaled(y), objective_factor, multipliers, values);
  for (std::size_t k = 0; k < hessian_rows_.size(); ++k) values[k] *= scales_[hessian_rows_[k]] * scales_[hessian_columns_[k]];
}

}  // namespace toptraj
