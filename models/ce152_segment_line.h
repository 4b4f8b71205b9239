// The line's extension piece by piece, shared by both ce152 loops' extensions by segments
// (models/ce152_lqr_certificate_flow.cpp, models/ce152_certificate_flow.cpp): per side, pieces
// contiguous with the bound, 5 % of it at first (at least 1 µm), doubled after a proof and
// halved after a failure, down to 1 µm, within max_steps validated steps per side.
#pragma once
#include <algorithm>
#include <sstream>
#include <string>

#include "engine/closed_loop.h"
#include "engine/interval.h"
#include "engine/validated_flow.h"

namespace roasweep::ce152 {

struct LineExtension {
  double bound[2] = {0.0, 0.0};  // low, high (SI, positive)
  long pieces = 0;
  double t_enter = 0.0;  // the latest proven entry time
};

// `prove(X, fo)` proves the piece X (SI displacements) with fo.max_steps set per piece; the
// sides end at room[0] (low) and room[1] (high).
template <class Prove>
LineExtension extend_line(const double start[2], const double room[2], long max_steps, validated::FlowOptions fo,
                          Prove&& prove) {
  LineExtension r;
  for (int side = 0; side < 2; ++side) {
    const int dir = side == 0 ? -1 : 1;
    long used = 0;
    double b = start[side], w = std::max(1e-6, 0.05 * b);
    while (w >= 1e-6 && b < room[side] && used < max_steps) {
      fo.max_steps = std::min<long>(static_cast<long>(fo.t_max / fo.h) + 1, max_steps - used);
      const double e = std::min(b + w, room[side]);
      const Interval X = dir > 0 ? Interval(b, e) : Interval(-e, -b);
      const validated::FlowResult fr = prove(X, fo);
      used += std::max<long>(fr.steps, 1);
      if (fr.proven) {
        b = e;
        ++r.pieces;
        r.t_enter = std::max(r.t_enter, fr.t_enter);
        w *= 2.0;
      } else {
        w *= 0.5;
      }
    }
    r.bound[side] = b;
  }
  return r;
}

// `ext` (a copy of the certified interval at level c > 0) extended on both sides by
// extend_line within the device range (set point to x_min below, to 0 above), pieces proven
// by `prove` with the loops' common flow options (step h, 5 s, entry tested every 4 steps);
// the proof text gains "; extended by validated integration of " + `method` and the bounds.
template <class Prove>
void extend_certified(CertifiedInterval& ext, double set_point_m, double x_min_m, long max_steps, double h,
                      const std::string& method, Prove&& prove) {
  validated::FlowOptions fo;
  fo.h = h;
  fo.t_max = 5.0;
  fo.check_every = 4;
  const double start[2] = {ext.low, ext.high};
  const double room[2] = {set_point_m - x_min_m, -set_point_m};
  const LineExtension le = extend_line(start, room, max_steps, fo, prove);
  std::ostringstream os;
  os.precision(4);
  os << "; extended by validated integration of " << method << " until inside E_c: low " << ext.low * 1e3 << " -> "
     << le.bound[0] * 1e3 << " mm, high " << ext.high * 1e3 << " -> " << le.bound[1] * 1e3 << " mm (" << le.pieces
     << " pieces, entry within " << le.t_enter << " s)";
  ext.low = le.bound[0];
  ext.high = le.bound[1];
  ext.proof += os.str();
}

}  // namespace roasweep::ce152
