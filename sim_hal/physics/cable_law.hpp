#pragma once
// The cable model: a tension-only spring-damper between two endcaps.

namespace sb::sim {

// Tension of a cable of current length L, rest length L0, lengthening at rate dL/dt.
// A slack cable (L <= L0) carries nothing. A taut one pulls with k·(L−L0) + c·dL/dt, but the
// damper may only reduce the pull to zero, never push: a cable cannot transmit compression.
inline double cable_tension_N(double length_m, double rest_length_m, double length_rate_mps,
                              double stiffness_N_per_m, double damping_Ns_per_m) {
  if (length_m <= rest_length_m) return 0.0;
  const double tension =
      stiffness_N_per_m * (length_m - rest_length_m) + damping_Ns_per_m * length_rate_mps;
  return tension > 0.0 ? tension : 0.0;
}

}  // namespace sb::sim
