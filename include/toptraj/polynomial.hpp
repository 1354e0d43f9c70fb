#pragma once
// Real polynomials in one variable, coefficients in ascending powers: p(x) = sum_k c[k] x^k.
// Used by the exact limit checks: extrema come from the roots of the derivative, never from sampling.

#include <cstddef>
#include <span>
#include <vector>

namespace toptraj {

/// Value of the polynomial at x (Horner's scheme, from 0: the highest coefficient is 0 x + c_n).
inline double evaluate_polynomial(std::span<const double> coefficients, double x) {
  double value = 0.0;
  for (std::size_t k = coefficients.size(); k-- > 0;) value = value * x + coefficients[k];
  return value;
}

/// Coefficients of the derivative (one fewer; empty for a constant).
std::vector<double> differentiate_polynomial(std::span<const double> coefficients);

/// Real roots in [lower, upper], ascending. Monotone intervals are isolated by the roots of the
/// derivative (recursively) and each sign change is bracketed and bisected to full precision.
std::vector<double> real_roots_in_interval(std::span<const double> coefficients, double lower, double upper);

/// The same roots written to `roots`, which must have room for coefficients.size() - 1 of them; returns their
/// count. Does not allocate.
int real_roots_in_interval(std::span<const double> coefficients, double lower, double upper, std::span<double> roots);

/// Candidates for the extrema on [lower, upper]: the two ends and every real root of the derivative.
std::vector<double> extremum_candidates(std::span<const double> coefficients, double lower, double upper);

/// The same candidates in the same order written to `candidates`, which must have room for coefficients.size() + 1
/// of them; returns their count. Does not allocate.
int extremum_candidates(std::span<const double> coefficients, double lower, double upper, std::span<double> candidates);

/// Largest |p(x)| over [lower, upper], exact up to rounding.
double max_abs_on_interval(std::span<const double> coefficients, double lower, double upper);

/// Smallest p(x) over [lower, upper] and where it is attained.
struct PolynomialMinimum {
  double argument = 0.0;  ///< x of the minimum
  double value = 0.0;     ///< p(x)
};
PolynomialMinimum minimize_on_interval(std::span<const double> coefficients, double lower, double upper);

}  // namespace toptraj
