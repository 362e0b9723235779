// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Where the programs find their default files (sim.yaml, robots/iiwa14.urdf, the experiments of
/// config/), in a checkout and after `cmake --install`.
#pragma once

#include <string>

namespace dmpfield {

/// The data folder: $DMPFIELD_ROOT/config when DMPFIELD_ROOT is set and not empty; else, from the
/// folder B of the running executable (/proc/self/exe), B/../share/dmpfield when it exists (an
/// installed program, P/bin -> P/share/dmpfield), else B/../../config when it exists (the build
/// tree, `repo/build/bin` -> `repo/config`); "." when none is found. Never throws; allocates
/// (start-up only).
std::string data_dir();

}  // namespace dmpfield
