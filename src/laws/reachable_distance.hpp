#pragma once
// Private: the farthest and the nearest distance one joint can cover between two velocities in a given time under
// box limits (docs/trapezoid-opt.md, "Reachable distances"), with their first and second derivatives. The rows of
// the trapezoid-opt NLP (nlp/trapezoid_nlp.cpp, in scaled units: velocity limit 1) and the caps of its raised warm
// start (laws/waypoint_speed_raise.cpp, in the problem's units) are these two functions.
//
// The farthest profile ramps at +a from v0 towards the peak p = (a T + v0 + v1) / 2 and at -a down to v1, coasting
// at vmax where p would exceed it (§3, eqs. 23-29):
//   farthest(v0, v1, T) = a T^2 / 4 + (v0 + v1) T / 2 - (v1 - v0)^2 / (4a)      when a T + v0 + v1 <= 2 vmax,
//                         vmax T - ((vmax - v0)^2 + (vmax - v1)^2) / (2a)      otherwise;
//   nearest(v0, v1, T)  = -farthest(-v0, -v1, T).
// Both functions are inlined into every caller, so that one which reads only the value computes only the value.

namespace toptraj {

/// A reach [rad, or scaled] with its derivatives in (T, v0, v1).
struct Reach {
  double value = 0.0;                       ///< the distance
  double d_t = 0.0, d_v0 = 0.0, d_v1 = 0.0;  ///< first derivatives
  double h_tt = 0.0, h_tv0 = 0.0, h_tv1 = 0.0, h_v0v0 = 0.0, h_v1v1 = 0.0, h_v0v1 = 0.0;  ///< second derivatives
};

/// Farthest distance from velocity `v0` to `v1` in the time `t` with acceleration limit `a` and velocity limit
/// `vmax` (any consistent units; |v0|, |v1| <= vmax, a > 0).
[[gnu::always_inline]] inline Reach farthest_reach(double v0, double v1, double t, double a, double vmax) {
  Reach r;
  if (a * t + v0 + v1 <= 2.0 * vmax) {  // triangle: the peak (a T + v0 + v1) / 2 stays within the limit
    const double w = v1 - v0;
    r.value = a * t * t / 4.0 + (v0 + v1) * t / 2.0 - w * w / (4.0 * a);
    r.d_t = (a * t + v0 + v1) / 2.0;
    r.d_v0 = t / 2.0 + w / (2.0 * a);
    r.d_v1 = t / 2.0 - w / (2.0 * a);
    r.h_tt = a / 2.0;
    r.h_tv0 = r.h_tv1 = 0.5;
    r.h_v0v0 = r.h_v1v1 = -1.0 / (2.0 * a);
    r.h_v0v1 = 1.0 / (2.0 * a);
  } else {  // trapezoid: coast at the limit
    r.value = vmax * t - ((vmax - v0) * (vmax - v0) + (vmax - v1) * (vmax - v1)) / (2.0 * a);
    r.d_t = vmax;
    r.d_v0 = (vmax - v0) / a;
    r.d_v1 = (vmax - v1) / a;
    r.h_v0v0 = r.h_v1v1 = -1.0 / a;
  }
  return r;
}

/// Nearest distance: the mirror image of the farthest, -farthest_reach(-v0, -v1, t, a, vmax).
[[gnu::always_inline]] inline Reach nearest_reach(double v0, double v1, double t, double a, double vmax) {
  const Reach f = farthest_reach(-v0, -v1, t, a, vmax);
  Reach r;
  r.value = -f.value;
  r.d_t = -f.d_t;
  r.d_v0 = f.d_v0;
  r.d_v1 = f.d_v1;
  r.h_tt = -f.h_tt;
  r.h_tv0 = f.h_tv0;
  r.h_tv1 = f.h_tv1;
  r.h_v0v0 = -f.h_v0v0;
  r.h_v1v1 = -f.h_v1v1;
  r.h_v0v1 = -f.h_v0v1;
  return r;
}

}  // namespace toptraj
