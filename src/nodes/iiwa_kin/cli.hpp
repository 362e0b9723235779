// SPDX-License-Identifier: BSD-3-Clause
// iiwa-kin: forward and inverse kinematics of the iiwa URDF from the command line.
//   iiwa-kin fk --q q1,...,qN [--frame NAME] [--urdf PATH] [--json]
//   iiwa-kin ik --position x,y,z --orientation w,x,y,z [--seed q1,...,qN] [--frame NAME]
//               [--urdf PATH] [--json]
// Units m and rad; quaternions scalar first [w, x, y, z], normalised on input, w >= 0 on output.
// Default URDF: robots/iiwa14.urdf of the data folder (dmpfield/config/data_dir.hpp: the
// repository's config/, or <prefix>/share/dmpfield when installed). Default frame: iiwa_link_ee;
// default IK seed: q = 0. The flags are read by the programs' shared parser
// (common/command_line.hpp): each at most once, --json anywhere after the command.
#pragma once

#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace dmpfield::iiwa_kin {

// Exit codes of run().
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // the URDF cannot be loaded, or IK did not converge
constexpr int kExitUsage = 2;  // bad command line (one line on err names flag, value, expectation)

// A bad command line: the message names the flag, its value and what was expected.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The URDF used without --urdf (see the file comment).
std::string default_urdf_path();

// Runs the command line (args without the program name; "--help" prints the usage); prints
// results on out and one line per error on err. Returns one of the exit codes above.
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace dmpfield::iiwa_kin
