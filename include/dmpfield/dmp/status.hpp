/// @file
/// Result of a real-time call: the tick never throws.
#pragma once

namespace dmpfield {

enum class Status {
  kOk,
  kInvalidArgument,  ///< a size mismatch or a non-finite or out-of-range value: nothing was changed
};

}  // namespace dmpfield
