#include "toptraj/polynomial.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace toptraj {
namespace {

// Highest degree handled without allocation: |q - w|^2 of a quintic piece has degree 10.
constexpr int kMaxDegree = 16;
using Coefficients = std::array<double, kMaxDegree + 1>;
using Roots = std::array<double, kMaxDegree>;

// Degree after dropping exactly-zero leading coefficients; -1 for the zero polynomial.
int effective_degree(const double* coefficients, int size) {
  int degree = size - 1;
  while (degree >= 0 && coefficients[degree] == 0.0) --degree;
  return degree;
}

double evaluate(const double* coefficients, int degree, double x) {
  double value = 0.0;
  for (int k = degree; k >= 0; --k) value = value * x + coefficients[k];
  return value;
}

// Root of a polynomial that is monotone on [lower, upper] with a sign change: regula falsi with the
// Illinois modification, falling back to bisection, to full precision.
double bracketed_root(const double* coefficients, int degree, double lower, double upper, double value_lower,
                      double value_upper) {
  int side = 0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    double middle = (lower * value_upper - upper * value_lower) / (value_upper - value_lower);
    if (!(middle > lower && middle < upper)) middle = 0.5 * (lower + upper);
    const double value = evaluate(coefficients, degree, middle);
    if (value == 0.0) return middle;
    if ((value < 0.0) == (value_lower < 0.0)) {
      lower = middle;
      value_lower = value;
      if (side == -1) value_upper *= 0.5;
      side = -1;
    } else {
      upper = middle;
      value_upper = value;
      if (side == 1) value_lower *= 0.5;
      side = 1;
    }
    if (upper - lower <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(lower))) break;
  }
  return 0.5 * (lower + upper);
}

// Writes the real roots in [lower, upper] (ascending) to `roots`; returns their count. Between consecutive
// roots of the derivative the polynomial is monotone, so each such interval holds at most one root.
int roots_in_interval(const double* coefficients, int size, double lower, double upper, double* roots) {
  const int degree = effective_degree(coefficients, size);
  if (degree <= 0 || !(lower <= upper)) return 0;
  if (degree == 1) {
    const double root = -coefficients[0] / coefficients[1];
    if (!(root >= lower && root <= upper)) return 0;
    roots[0] = root;
    return 1;
  }
  Coefficients derivative{};
  for (int k = 1; k <= degree; ++k) derivative[k - 1] = static_cast<double>(k) * coefficients[k];
  Roots critical{};
  const int critical_count = roots_in_interval(derivative.data(), degree, lower, upper, critical.data());

  int count = 0;
  double left = lower;
  double value_left = evaluate(coefficients, degree, left);
  if (value_left == 0.0) roots[count++] = left;
  for (int i = 0; i <= critical_count; ++i) {
    const double right = i < critical_count ? critical[i] : upper;
    if (!(right > left)) continue;
    const double value_right = evaluate(coefficients, degree, right);
    if (value_right == 0.0) {
      roots[count++] = right;
    } else if (value_left != 0.0 && (value_left < 0.0) != (value_right < 0.0)) {
      roots[count++] = bracketed_root(coefficients, degree, left, right, value_left, value_right);
    }
    left = right;
    value_left = value_right;
  }
  return count;
}

void require_supported_degree(std::span<const double> coefficients) {
  if (coefficients.size() > static_cast<std::size_t>(kMaxDegree) + 1)
    throw std::invalid_argument("polynomial: degree " + std::to_string(coefficients.size() - 1) +
                                " exceeds the supported " + std::to_string(kMaxDegree));
}

void require_room(std::span<double> out, std::size_t needed) {
  if (out.size() < needed)
    throw std::invalid_argument("polynomial: room for " + std::to_string(out.size()) + " values, " +
                                std::to_string(needed) + " needed");
}

// Calls visit(x) for both ends and every real root of the derivative in [lower, upper], without allocating.
template <class Visit>
void visit_extremum_candidates(std::span<const double> coefficients, double lower, double upper, Visit&& visit) {
  require_supported_degree(coefficients);
  visit(lower);
  visit(upper);
  const int degree = effective_degree(coefficients.data(), static_cast<int>(coefficients.size()));
  if (degree <= 1) return;  // monotone: the ends are the extrema
  Coefficients derivative{};
  for (int k = 1; k <= degree; ++k) derivative[k - 1] = static_cast<double>(k) * coefficients[k];
  Roots roots{};
  const int count = roots_in_interval(derivative.data(), degree, lower, upper, roots.data());
  for (int i = 0; i < count; ++i) visit(roots[i]);
}

}  // namespace

std::vector<double> differentiate_polynomial(std::span<const double> coefficients) {
  std::vector<double> derivative;
  for (std::size_t k = 1; k < coefficients.size(); ++k) derivative.push_back(static_cast<double>(k) * coefficients[k]);
  return derivative;
}

std::vector<double> real_roots_in_interval(std::span<const double> coefficients, double lower, double upper) {
  require_supported_degree(coefficients);
  Roots roots{};
  const int count = roots_in_interval(coefficients.data(), static_cast<int>(coefficients.size()), lower, upper, roots.data());
  return std::vector<double>(roots.begin(), roots.begin() + count);
}

int real_roots_in_interval(std::span<const double> coefficients, double lower, double upper, std::span<double> roots) {
  require_supported_degree(coefficients);
  require_room(roots, coefficients.size() - std::min<std::size_t>(coefficients.size(), 1));
  return roots_in_interval(coefficients.data(), static_cast<int>(coefficients.size()), lower, upper, roots.data());
}

std::vector<double> extremum_candidates(std::span<const double> coefficients, double lower, double upper) {
  std::vector<double> candidates;
  visit_extremum_candidates(coefficients, lower, upper, [&](double x) { candidates.push_back(x); });
  return candidates;
}

int extremum_candidates(std::span<const double> coefficients, double lower, double upper, std::span<double> candidates) {
  require_room(candidates, coefficients.size() + 1);
  int count = 0;
  visit_extremum_candidates(coefficients, lower, upper, [&](double x) { candidates[count++] = x; });
  return count;
}

double max_abs_on_interval(std::span<const double> coefficients, double lower, double upper) {
  double largest = 0.0;
  visit_extremum_candidates(coefficients, lower, upper, [&](double x) {
    const double value = std::abs(evaluate_polynomial(coefficients, x));
    if (!(value <= largest) && !std::isnan(largest)) largest = value;  // a NaN wins and stays, so it cannot hide
  });
  return largest;
}

PolynomialMinimum minimize_on_interval(std::span<const double> coefficients, double lower, double upper) {
  PolynomialMinimum best{lower, evaluate_polynomial(coefficients, lower)};
  visit_extremum_candidates(coefficients, lower, upper, [&](double x) {
    const double value = evaluate_polynomial(coefficients, x);
    if (value < best.value) best = {x, value};
  });
  return best;
}

}  // namespace toptraj
