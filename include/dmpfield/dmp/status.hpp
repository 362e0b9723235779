// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Result of a real-time call: the tick never throws.
#pragma once

namespace dmpfield {

/// What a real-time call did.
enum class Status {
  kOk,               ///< done
  kInvalidArgument,  ///< a size mismatch or a non-finite or out-of-range value: nothing was changed
};

}  // namespace dmpfield
