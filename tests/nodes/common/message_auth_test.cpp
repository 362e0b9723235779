// SPDX-License-Identifier: BSD-3-Clause
// Message authentication (src/nodes/common/message_auth.hpp): signing and verifying each of the
// four message types, tampering (every single flipped bit), wrong keys, unsigned messages,
// channel binding, replays, stale and future stamps, the sequence table, key files, and that
// signing and verifying allocate nothing.
#include <sys/stat.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "common/message_auth.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner_goal_t.hpp"
#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace {

using namespace dmpfield;
using nodes::AuthCheck;
using nodes::AuthFault;
using nodes::MessageKey;
using nodes::MessageVerifier;
using test::expect_throw;

constexpr std::int64_t kNow = 1700000000000000;  // us since the Unix epoch: the tests' "now"

std::shared_ptr<const MessageKey> key_of(unsigned char first) {
  unsigned char bytes[32];
  for (int i = 0; i < 32; ++i) bytes[i] = static_cast<unsigned char>(first + i);
  return std::make_shared<const MessageKey>(bytes, sizeof(bytes));
}

template <class Message>
std::vector<std::uint8_t> encode(const Message& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  assert_int_equal(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())), bytes.size());
  return bytes;
}

// Not inlined: GCC 12 warns of a maybe-uninitialised hash inside lcm-gen's inlined decode().
template <class Message>
__attribute__((noinline)) int decode(Message& msg, const std::vector<std::uint8_t>& bytes,
                                     int size) {
  return msg.decode(bytes.data(), 0, size);
}

iiwa_status_t status_message() {
  iiwa_status_t m{};
  m.utime = 123000;
  m.num_joints = 7;
  for (auto* a : {&m.joint_position_measured, &m.joint_velocity_estimated,
                  &m.joint_velocity_commanded, &m.joint_torque_measured}) {
    a->assign(7, 0.25);
  }
  m.sender_id = 77;
  m.sequence = 5;
  return m;
}

iiwa_command_t command_message() {
  iiwa_command_t m{};
  m.utime = 4000;
  m.num_joints = 7;
  m.joint_velocity.assign(7, -0.1);
  m.status_utime = 123000;
  m.sender_id = 78;
  m.sequence = 9;
  return m;
}

obstacles_t obstacles_message(int n) {
  obstacles_t m{};
  m.utime = kNow;
  m.num_obstacles = n;
  m.obstacles.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    m.obstacles[i].id = i;
    m.obstacles[i].position[0] = 0.5;
    m.obstacles[i].radius = 0.05;
  }
  m.sender_id = 79;
  m.sequence = 2;
  return m;
}

planner_goal_t goal_message() {
  planner_goal_t m{};
  m.utime = kNow;
  m.position[0] = 0.4;
  m.orientation[0] = 1.0;
  m.sender_id = 80;
  m.sequence = 1;
  return m;
}

// Every type's typical encoding with its channel.
struct Sample {
  const char* channel;
  std::vector<std::uint8_t> bytes;
};
std::vector<Sample> samples() {
  return {{"IIWA_STATUS", encode(status_message())},
          {"IIWA_COMMAND", encode(command_message())},
          {"OBSTACLES", encode(obstacles_message(1))},
          {"PLANNER_GOAL", encode(goal_message())}};
}

void signed_messages_verify_and_decode(void**) {
  const auto key = key_of(1);
  for (Sample& s : samples()) {
    nodes::sign_message(*key, s.channel, s.bytes.data(), static_cast<int>(s.bytes.size()),
                        kNow - 2000);
    MessageVerifier verifier(key, false);
    const AuthCheck check =
        verifier.authenticate(s.channel, s.bytes.data(), static_cast<int>(s.bytes.size()), kNow);
    if (!check.ok()) std::fprintf(stderr, "%s: %s\n", s.channel, describe(check).c_str());
    assert_true(check.ok());
    ASSERT_NEAR(check.age, 2e-3, 1e-9);
    assert_true(verifier.accept_sequence(check.sender_id, check.sequence, kNow).ok());
  }
  // The decoded fields: auth_utime as signed, the mac nonzero, the rest unchanged.
  const auto key2 = key_of(1);
  iiwa_status_t status = status_message();
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(status.getEncodedSize()));
  const int size = nodes::encode_signed(status, bytes.data(), static_cast<int>(bytes.size()),
                                        "IIWA_STATUS", key2.get(), kNow);
  assert_int_equal(size, bytes.size());
  iiwa_status_t decoded{};
  assert_int_equal(decode(decoded, bytes, size), size);
  assert_int_equal(decoded.auth_utime, kNow);
  assert_int_equal(decoded.sender_id, 77);
  assert_int_equal(decoded.sequence, 5);
  int nonzero = 0;
  for (auto b : decoded.mac) nonzero += b != 0;
  assert_true(nonzero > 0);
  // Without a key encode_signed leaves auth_utime and mac zero.
  assert_int_equal(nodes::encode_signed(status, bytes.data(), size, "IIWA_STATUS", nullptr, kNow),
                   size);
  assert_int_equal(decode(decoded, bytes, size), size);
  assert_int_equal(decoded.auth_utime, 0);
  for (auto b : decoded.mac) assert_int_equal(b, 0);
}

// The MAC is keyed BLAKE2b-256 of the channel, a NUL and the bytes, the key BLAKE2b-256 of
// "dmpfield message key", a NUL and the key material (value from Python's hashlib.blake2b).
void mac_is_keyed_blake2b_of_channel_and_bytes(void**) {
  const auto key = key_of(0);
  const char text[] = "what do ya want for nothing?";
  unsigned char mac[32];
  key->mac("IIWA_COMMAND", text, std::strlen(text), mac);
  char hex[65];
  for (int i = 0; i < 32; ++i) std::snprintf(hex + 2 * i, 3, "%02x", mac[i]);
  assert_string_equal(hex, "32f06f79a3df8dd42d0f94736e99b0afbbf907e3b987f449ae44b632705a5220");
}

void every_flipped_bit_is_rejected(void**) {
  const auto key = key_of(1);
  for (Sample& s : samples()) {
    const int size = static_cast<int>(s.bytes.size());
    nodes::sign_message(*key, s.channel, s.bytes.data(), size, kNow);
    MessageVerifier verifier(key, false);
    int rejected = 0;
    for (int i = 0; i < size; ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        std::vector<std::uint8_t> tampered = s.bytes;
        tampered[i] ^= static_cast<std::uint8_t>(1u << bit);
        const AuthCheck check = verifier.authenticate(s.channel, tampered.data(), size, kNow);
        if (check.ok()) {
          std::fprintf(stderr, "%s: byte %d bit %d flipped: accepted\n", s.channel, i, bit);
        }
        rejected += !check.ok();
      }
    }
    assert_int_equal(rejected, 8 * size);
    assert_int_equal(verifier.rejected(AuthFault::kBadMac), 8 * size);
    // The untampered message still verifies.
    assert_true(verifier.authenticate(s.channel, s.bytes.data(), size, kNow).ok());
  }
}

void wrong_key_unsigned_short_and_other_channel_are_rejected(void**) {
  const auto key = key_of(1);
  const auto other = key_of(2);
  std::vector<std::uint8_t> bytes = encode(command_message());
  const int size = static_cast<int>(bytes.size());
  MessageVerifier verifier(key, false);
  // Unsigned (an unkeyed sender): mac all zeros.
  AuthCheck check = verifier.authenticate("IIWA_COMMAND", bytes.data(), size, kNow);
  assert_int_equal(check.fault, AuthFault::kUnsigned);
  assert_true(check.log);
  assert_true(describe(check).find("not signed") != std::string::npos);
  // Another key.
  nodes::sign_message(*other, "IIWA_COMMAND", bytes.data(), size, kNow);
  check = verifier.authenticate("IIWA_COMMAND", bytes.data(), size, kNow);
  assert_int_equal(check.fault, AuthFault::kBadMac);
  assert_true(describe(check).find("another key") != std::string::npos);
  // Signed for another channel.
  nodes::sign_message(*key, "PLANNER_OBSTACLES", bytes.data(), size, kNow);
  assert_int_equal(verifier.authenticate("IIWA_COMMAND", bytes.data(), size, kNow).fault,
                   AuthFault::kBadMac);
  assert_true(verifier.authenticate("PLANNER_OBSTACLES", bytes.data(), size, kNow).ok());
  // Too short for a trailer, and cut.
  check = verifier.authenticate("IIWA_COMMAND", bytes.data(), 40, kNow);
  assert_int_equal(check.fault, AuthFault::kTooShort);
  assert_true(describe(check).find("40 bytes") != std::string::npos);
  assert_int_equal(verifier.authenticate("IIWA_COMMAND", bytes.data(), size - 1, kNow).fault,
                   AuthFault::kBadMac);
  assert_int_equal(verifier.rejected(), 5);
  // An unkeyed receiver takes all of them (it does not look at the field).
  MessageVerifier unkeyed(nullptr, false);
  assert_true(unkeyed.authenticate("IIWA_COMMAND", bytes.data(), size, kNow).ok());
  assert_true(unkeyed.authenticate("IIWA_COMMAND", bytes.data(), 3, kNow).ok());
  assert_true(unkeyed.accept_sequence(5, 1, kNow).ok());
  assert_true(unkeyed.accept_sequence(5, 1, kNow).ok());
}

void stale_and_future_stamps_are_rejected(void**) {
  const auto key = key_of(1);
  std::vector<std::uint8_t> bytes = encode(goal_message());
  const int size = static_cast<int>(bytes.size());
  MessageVerifier verifier(key, false);
  const struct {
    std::int64_t signed_at;
    AuthFault fault;
  } cases[] = {{kNow - 999000, AuthFault::kNone},
               {kNow + 999000, AuthFault::kNone},
               {kNow - 1001000, AuthFault::kStale},
               {kNow - 3600000000LL, AuthFault::kStale},  // a log of an hour ago
               {kNow + 1001000, AuthFault::kFuture},
               {0, AuthFault::kStale}};
  for (const auto& c : cases) {
    nodes::sign_message(*key, "PLANNER_GOAL", bytes.data(), size, c.signed_at);
    const AuthCheck check = verifier.authenticate("PLANNER_GOAL", bytes.data(), size, kNow);
    assert_int_equal(check.fault, c.fault);
  }
  nodes::sign_message(*key, "PLANNER_GOAL", bytes.data(), size, kNow - 3600000000LL);
  const AuthCheck stale = verifier.authenticate("PLANNER_GOAL", bytes.data(), size, kNow);
  assert_true(describe(stale).find("3600.000 s before") != std::string::npos);
}

void replays_are_rejected_per_sender(void**) {
  const auto key = key_of(1);
  MessageVerifier verifier(key, false);
  assert_true(verifier.accept_sequence(11, 1, kNow).ok());
  assert_true(verifier.accept_sequence(11, 2, kNow).ok());
  assert_true(verifier.accept_sequence(22, 1, kNow).ok());  // another sender has its own count
  AuthCheck check = verifier.accept_sequence(11, 2, kNow);  // the same message again
  assert_int_equal(check.fault, AuthFault::kReplay);
  assert_int_equal(check.last_sequence, 2);
  assert_true(describe(check).find("sequence 2 not above the last one's 2") != std::string::npos);
  assert_int_equal(verifier.accept_sequence(11, 1, kNow).fault, AuthFault::kReplay);
  assert_true(verifier.accept_sequence(11, 7, kNow).ok());  // gaps are fine (lost messages)
  assert_int_equal(verifier.accept_sequence(0, 1, kNow).fault, AuthFault::kNoSender);
  // Unkeyed with sequence_without_key: the same rule; sender 0 is taken unchecked.
  MessageVerifier unkeyed(nullptr, true);
  assert_true(unkeyed.accept_sequence(11, 3, kNow).ok());
  assert_int_equal(unkeyed.accept_sequence(11, 3, kNow).fault, AuthFault::kReplay);
  assert_true(unkeyed.accept_sequence(0, 3, kNow).ok());
  assert_true(unkeyed.accept_sequence(0, 3, kNow).ok());
}

void sequence_table_never_forgets_a_recent_sender(void**) {
  nodes::SequenceGuard keyed(nodes::kAuthWindow);
  for (int i = 1; i <= nodes::SequenceGuard::kSenders; ++i) {
    assert_int_equal(keyed.accept(i, 1, 100.0 + 0.01 * i), AuthFault::kNone);
  }
  // A 17th sender while all were heard within twice the window: refused, none forgotten.
  assert_int_equal(keyed.accept(99, 1, 101.5), AuthFault::kTooManySenders);
  assert_int_equal(keyed.accept(1, 1, 101.5), AuthFault::kReplay);
  // Later the least recently heard (sender 1) is replaced; the others still count.
  assert_int_equal(keyed.accept(99, 1, 102.02), AuthFault::kNone);
  assert_int_equal(keyed.accept(2, 1, 102.02), AuthFault::kReplay);
  // Without a window the least recently heard is replaced at once.
  nodes::SequenceGuard plain(0.0);
  for (int i = 1; i <= nodes::SequenceGuard::kSenders; ++i) plain.accept(i, 5, 1.0 * i);
  assert_int_equal(plain.accept(99, 1, 20.0), AuthFault::kNone);
  assert_int_equal(plain.accept(1, 5, 21.0), AuthFault::kNone);  // forgotten
  assert_int_equal(plain.accept(3, 5, 22.0), AuthFault::kReplay);
}

void key_files_are_checked(void**) {
  const test::ScratchDir dir;
  auto write = [&](const std::string& name, std::size_t size, mode_t mode) {
    const std::string path = dir.file(name);
    std::ofstream out(path, std::ios::binary);
    for (std::size_t i = 0; i < size; ++i) out.put(static_cast<char>(i * 37 + 1));
    out.close();
    chmod(path.c_str(), mode);
    return path;
  };
  const std::string good = write("good.key", 32, 0600);
  const auto key = nodes::load_message_key(good);
  unsigned char expected[32];
  unsigned char got[32];
  unsigned char bytes[32];
  for (int i = 0; i < 32; ++i) bytes[i] = static_cast<unsigned char>(i * 37 + 1);
  MessageKey(bytes, 32).mac("C", "x", 1, expected);
  key->mac("C", "x", 1, got);
  assert_memory_equal(expected, got, 32);
  nodes::load_message_key(write("readonly.key", 64, 0400));
  expect_throw<std::invalid_argument>([&] { nodes::load_message_key(dir.file("none.key")); },
                                      {"key file '", "none.key'", "No such file", "tools/keygen"});
  const std::string shorter = write("short.key", 31, 0600);
  expect_throw<std::invalid_argument>([&] { nodes::load_message_key(shorter); },
                                      {"short.key'", "31 bytes", "expected 32 to 4096"});
  const std::string longer = write("long.key", 4097, 0600);
  expect_throw<std::invalid_argument>([&] { nodes::load_message_key(longer); },
                                      {"long.key'", "4097 bytes"});
  const std::string open = write("open.key", 32, 0644);
  expect_throw<std::invalid_argument>([&] { nodes::load_message_key(open); },
                                      {"open.key'", "mode 0644", "group or others", "chmod 600"});
  const std::string group = write("group.key", 32, 0640);
  expect_throw<std::invalid_argument>([&] { nodes::load_message_key(group); }, {"mode 0640"});
  expect_throw<std::invalid_argument>([&] { nodes::load_message_key(dir.file("")); },
                                      {"not a regular file"});
}

void signing_and_verifying_allocate_nothing(void**) {
  const auto key = key_of(1);
  MessageVerifier verifier(key, false);
  iiwa_command_t command = command_message();
  std::vector<std::uint8_t> buffer(static_cast<std::size_t>(command.getEncodedSize()));
  const int capacity = static_cast<int>(buffer.size());
  const std::size_t before = test::allocations();
  int accepted = 0;
  for (int i = 0; i < 100; ++i) {
    command.sequence = 100 + i;
    const int size =
        nodes::encode_signed(command, buffer.data(), capacity, "IIWA_COMMAND", key.get(), kNow + i);
    const AuthCheck check = verifier.authenticate("IIWA_COMMAND", buffer.data(), size, kNow + i);
    accepted += check.ok() && verifier.accept_sequence(check.sender_id, check.sequence, kNow).ok();
    buffer[5] ^= 1;  // and a rejected one
    accepted += verifier.authenticate("IIWA_COMMAND", buffer.data(), size, kNow + i).ok();
  }
  assert_int_equal(test::allocations() - before, 0);
  assert_int_equal(accepted, 100);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(signed_messages_verify_and_decode),
    cmocka_unit_test(mac_is_keyed_blake2b_of_channel_and_bytes),
    cmocka_unit_test(every_flipped_bit_is_rejected),
    cmocka_unit_test(wrong_key_unsigned_short_and_other_channel_are_rejected),
    cmocka_unit_test(stale_and_future_stamps_are_rejected),
    cmocka_unit_test(replays_are_rejected_per_sender),
    cmocka_unit_test(sequence_table_never_forgets_a_recent_sender),
    cmocka_unit_test(key_files_are_checked),
    cmocka_unit_test(signing_and_verifying_allocate_nothing))
// clang-format on
