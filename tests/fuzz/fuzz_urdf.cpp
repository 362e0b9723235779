// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the URDF path. The input is URDF text read by the planner's chain loader
// (SerialChain::from_urdf_string) for iiwa_link_0 -> iiwa_link_ee. Property: a valid chain or
// std::runtime_error / std::invalid_argument with a message; no crash, sanitizer report or hang;
// a chain that loads has finite limits with lower <= upper and positive velocity limits.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "dmpfield/kinematics/serial_chain.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const dmpfield::SerialChain chain =
        dmpfield::SerialChain::from_urdf_string(xml, "iiwa_link_0", "iiwa_link_ee");
    for (int i = 0; i < chain.num_joints(); ++i) {
      const double lo = chain.lower_limits()[i], hi = chain.upper_limits()[i];
      const double v = chain.velocity_limits()[i];
      if (!(std::isfinite(lo) && std::isfinite(hi) && lo <= hi && std::isfinite(v) && v > 0.0)) {
        std::fprintf(stderr, "fuzz_urdf: joint %d has limits [%g, %g], velocity %g\n", i, lo, hi,
                     v);
        std::abort();
      }
    }
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
