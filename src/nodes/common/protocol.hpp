// Which messages a node speaks on its status and command channels: the project's own
// (dmpfield.iiwa_status_t at 1 kHz, velocity commands) or Drake's iiwa protocol
// (drake.lcmt_iiwa_status every 5 ms, position commands), as drake-iiwa-driver and Drake's
// simulation do. The two have different fingerprints: a node rejects the other's messages.
#pragma once

#include <stdexcept>
#include <string>

namespace dmpfield::nodes {

enum class Protocol { kDmpfield, kDrake };

inline const char* to_string(Protocol protocol) {
  return protocol == Protocol::kDrake ? "drake" : "dmpfield";
}

// "dmpfield" or "drake"; throws std::invalid_argument("<where>: <text>: expected dmpfield or
// drake") otherwise.
inline Protocol parse_protocol(const std::string& text, const std::string& where) {
  if (text == "dmpfield") return Protocol::kDmpfield;
  if (text == "drake") return Protocol::kDrake;
  throw std::invalid_argument(where + " = " + text + ": expected dmpfield or drake");
}

}  // namespace dmpfield::nodes
