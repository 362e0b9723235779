// Decoding of LCM messages laid out as `int64_t utime; int32_t num_*; <arrays of num_* entries>`
// (iiwa_status_t, iiwa_command_t, obstacles_t). lcm-gen's decode() resizes the arrays to the
// count before it checks the data length, so a negative count throws and a huge one allocates
// without bound; decode_bounded() refuses such messages before decoding.
#pragma once

#include <cstdint>

namespace dmpfield::nodes {

// The int32 count at byte `offset` of an encoded message (big-endian), or -1 when the message is
// too short for it, the count is negative, or the bytes after it cannot hold that many entries of
// bytes_per_count bytes each.
inline std::int32_t bounded_count(const void* data, int size, int offset, int bytes_per_count) {
  constexpr int kCountBytes = 4;
  if (offset < 0 || size < offset + kCountBytes) return -1;
  const auto* bytes = static_cast<const std::uint8_t*>(data) + offset;
  const auto count =
      static_cast<std::int32_t>((std::uint32_t{bytes[0]} << 24) | (std::uint32_t{bytes[1]} << 16) |
                                (std::uint32_t{bytes[2]} << 8) | std::uint32_t{bytes[3]});
  if (count < 0 || count > (size - offset - kCountBytes) / bytes_per_count) return -1;
  return count;
}

// data, size: the received bytes. bytes_per_count: the fewest encoded bytes each unit of the
// count adds (8 per double array indexed by it). False (msg left unspecified) when the count is
// negative, the data cannot hold that many entries, or decode() fails.
template <class Message>
bool decode_bounded(Message& msg, const void* data, int size, int bytes_per_count) {
  constexpr int kCountOffset = 16;  // 8-byte type hash, then the 8-byte utime
  if (bounded_count(data, size, kCountOffset, bytes_per_count) < 0) return false;
  return msg.decode(data, 0, size) >= 0;
}

}  // namespace dmpfield::nodes
