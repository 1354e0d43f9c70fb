#pragma once
// Private: BLAS's idamax_ (the index of the largest |x_i|) for the whole program, in fewer instructions than the
// reference BLAS that Debian's Ipopt 3.11 is linked with. Ipopt takes every max-norm of a vector with it
// (DenseVector::Amax: its convergence test, line search, step sizes): 6.9 % of a trapezoid-opt solve's instructions
// at 1,000 waypoints (callgrind), 10 instructions per element in the reference.
//
// As getrusage() in ipopt_cpu_clock.hpp, a program linking this library binds Ipopt's calls (and any other
// library's) to this definition (CMakeLists.txt makes every program that links toptraj::ipopt take it). It
// returns the reference's index for every input: the first index of the largest |x_i|, a NaN never being the
// largest unless it is x_1 (the reference compares with > from x_1 on); 1 for n = 1; 0 for n < 1 or incx <= 0.

namespace toptraj::detail {

/// How many idamax_ calls this definition has answered in this process (tests: the binding works).
long long blas_idamax_calls();

}  // namespace toptraj::detail
