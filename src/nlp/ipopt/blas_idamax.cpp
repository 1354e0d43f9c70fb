#include "nlp/ipopt/blas_idamax.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace toptraj::detail {
namespace {

std::atomic<long long> idamax_calls{0};

// The largest |x_i| of n >= 1 values at stride 1, NaNs skipped unless x_0 is one (then NaN).
double largest_magnitude(const double* x, int n) {
  double largest = std::abs(x[0]);
  if (std::isnan(largest)) return largest;
  int i = 1;
#if defined(__SSE2__)
  const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFF));
  __m128d low = _mm_set1_pd(largest), high = low;
  for (; i + 4 <= n; i += 4) {
    // maxpd returns its second operand when the first is NaN: the running maxima never become NaN.
    low = _mm_max_pd(_mm_and_pd(_mm_loadu_pd(x + i), magnitude), low);
    high = _mm_max_pd(_mm_and_pd(_mm_loadu_pd(x + i + 2), magnitude), high);
  }
  const __m128d both = _mm_max_pd(low, high);
  largest = std::max(_mm_cvtsd_f64(both), _mm_cvtsd_f64(_mm_unpackhi_pd(both, both)));
#endif
  for (; i < n; ++i)
    if (const double value = std::abs(x[i]); value > largest) largest = value;
  return largest;
}

// The first i (from 0) with |x_i| == largest, of n >= 1 values at stride 1; largest is one of the |x_i|.
int first_index_of(const double* x, int n, double largest) {
  int i = 0;
#if defined(__SSE2__)
  const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFF));
  const __m128d target = _mm_set1_pd(largest);
  for (; i + 4 <= n; i += 4) {
    const __m128d low = _mm_cmpeq_pd(_mm_and_pd(_mm_loadu_pd(x + i), magnitude), target);
    const __m128d high = _mm_cmpeq_pd(_mm_and_pd(_mm_loadu_pd(x + i + 2), magnitude), target);
    if (_mm_movemask_pd(_mm_or_pd(low, high)) != 0) break;
  }
#endif
  for (; i < n; ++i)
    if (std::abs(x[i]) == largest) return i;
  return n - 1;  // not reached
}

// The reference's loop, for any stride >= 1.
int reference_index(const double* x, int n, int stride) {
  int index = 1;
  double largest = std::abs(x[0]);
  for (int i = 1; i < n; ++i)
    if (const double value = std::abs(x[static_cast<long>(i) * stride]); value > largest) {
      index = i + 1;
      largest = value;
    }
  return index;
}

}  // namespace

long long blas_idamax_calls() { return idamax_calls.load(); }

}  // namespace toptraj::detail

// The BLAS function (Fortran calling convention, 1-based index), replacing the library's for the whole program
// (see the header). At stride 1: the largest |x_i|, then the first index that reaches it, which is where the
// reference's running maximum last grew.
extern "C" int idamax_(const int* n_in, const double* x, const int* stride_in) {
  using namespace toptraj::detail;
  idamax_calls.fetch_add(1, std::memory_order_relaxed);
  const int n = *n_in, stride = *stride_in;
  if (n < 1 || stride <= 0) return 0;
  if (n == 1) return 1;
  if (stride != 1) return reference_index(x, n, stride);
  const double largest = largest_magnitude(x, n);
  if (std::isnan(largest)) return 1;  // x_1 is NaN: nothing compares greater than it
  return first_index_of(x, n, largest) + 1;
}
