// SPDX-License-Identifier: BSD-3-Clause
// obstacle-send: its options into an obstacle_t, motion with elapsed time, and the process's exit
// codes (2 for bad flags; the successful run publishes to the in-process memq:// provider only).
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "obstacle_send/obstacle_sender.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::obstacle_t;
using dmpfield::nodes::ObstacleSendOptions;

ObstacleSendOptions parse(std::vector<const char*> args) {
  args.insert(args.begin(), "obstacle-send");
  const dmpfield::nodes::CommandLine line(static_cast<int>(args.size()), args.data(),
                                          dmpfield::nodes::obstacle_send_options(),
                                          dmpfield::nodes::obstacle_send_switches());
  return dmpfield::nodes::parse_obstacle_send(line);
}

void full_options(void**) {
  const ObstacleSendOptions options =
      parse({"--id",        "7",   "--position", "0.5,-0.2,1", "--velocity", "0,0.1,0",
             "--radius",    "0.2", "--field",    "static",     "--eta",      "2",
             "--influence", "0.3", "--lifetime", "1.5",        "--rate",     "50",
             "--duration",  "2",   "--lcm-url",  "memq://"});
  const obstacle_t& o = options.obstacle;
  assert_int_equal(o.id, 7);
  assert_int_equal(o.action, obstacle_t::ADD_OR_UPDATE);
  ASSERT_NEAR(o.position[1], -0.2, 0.0);
  ASSERT_NEAR(o.velocity[1], 0.1, 0.0);
  ASSERT_NEAR(o.radius, 0.2, 0.0);
  assert_int_equal(o.field, obstacle_t::FIELD_STATIC);
  ASSERT_NEAR(o.eta, 2.0, 0.0);
  ASSERT_NEAR(o.influence, 0.3, 0.0);
  assert_true(std::isnan(o.lambda_));
  assert_true(std::isnan(o.beta));
  ASSERT_NEAR(o.lifetime, 1.5, 0.0);
  ASSERT_NEAR(options.rate, 50.0, 0.0);
  ASSERT_NEAR(options.duration, 2.0, 0.0);
  assert_string_equal(options.lcm_url.c_str(), "memq://");
}

void defaults_and_removal(void**) {
  ObstacleSendOptions options = parse({"--id", "1", "--position", "0,0,1"});
  ASSERT_NEAR(options.obstacle.radius, 0.05, 0.0);
  assert_int_equal(options.obstacle.field, obstacle_t::FIELD_DEFAULT);
  ASSERT_NEAR(options.obstacle.lifetime, 0.0, 0.0);
  ASSERT_NEAR(options.rate, 0.0, 0.0);
  options = parse({"--id", "3", "--remove"});
  assert_int_equal(options.obstacle.action, obstacle_t::REMOVE);
  assert_int_equal(options.obstacle.id, 3);
  options = parse({"--remove-all"});
  assert_int_equal(options.obstacle.action, obstacle_t::REMOVE_ALL);
}

// --field names every method (the code of obstacle_t.field), --semi-axes an ellipsoid.
void every_field_and_semi_axes(void**) {
  const struct {
    const char* name;
    int code;
  } fields[] = {{"dynamic", obstacle_t::FIELD_DYNAMIC},
                {"static", obstacle_t::FIELD_STATIC},
                {"steering", obstacle_t::FIELD_STEERING},
                {"volumetric", obstacle_t::FIELD_VOLUMETRIC},
                {"modulation", obstacle_t::FIELD_MODULATION}};
  for (const auto& f : fields) {
    const ObstacleSendOptions options =
        parse({"--id", "1", "--position", "0,0,1", "--field", f.name});
    assert_int_equal(options.obstacle.field, f.code);
    for (const double a : options.obstacle.semi_axes) ASSERT_NEAR(a, 0.0, 0.0);
  }
  const ObstacleSendOptions ellipsoid = parse(
      {"--id", "1", "--position", "0,0,1", "--field", "volumetric", "--semi-axes", "0.1,0.2,0.3"});
  ASSERT_NEAR(ellipsoid.obstacle.semi_axes[0], 0.1, 0.0);
  ASSERT_NEAR(ellipsoid.obstacle.semi_axes[2], 0.3, 0.0);
}

void position_moves_with_elapsed_time(void**) {
  const ObstacleSendOptions options =
      parse({"--id", "1", "--position", "1,2,3", "--velocity", "0.5,0,-1"});
  const obstacle_t moved = dmpfield::nodes::obstacle_at(options.obstacle, 2.0);
  ASSERT_NEAR(moved.position[0], 2.0, 1e-15);
  ASSERT_NEAR(moved.position[1], 2.0, 0.0);
  ASSERT_NEAR(moved.position[2], 1.0, 1e-15);
  ASSERT_NEAR(moved.velocity[2], -1.0, 0.0);
}

void bad_options_throw(void**) {
  const std::vector<std::vector<const char*>> bad = {
      {"--position", "0,0,1"},
      {"--id", "1"},
      {"--id", "x", "--position", "0,0,1"},
      {"--id", "1", "--position", "0,0"},
      {"--id", "1", "--position", "0,0,1", "--radius", "-1"},
      {"--id", "1", "--position", "0,0,1", "--field", "magnetic"},
      {"--id", "1", "--position", "0,0,1", "--beta", "0.5"},
      {"--id", "1", "--position", "0,0,1", "--rate", "10"},
      {"--id", "1", "--position", "0,0,1", "--rate", "0", "--duration", "1"},
      {"--id", "1", "--remove", "--remove-all"},
      {"--id", "1", "--position", "0,0,1", "--semi-axes", "0.1,0.2,0.3"},
      {"--id", "1", "--position", "0,0,1", "--field", "static", "--semi-axes", "0.1,0.2,0.3"},
      {"--id", "1", "--position", "0,0,1", "--field", "volumetric", "--semi-axes", "0.1,0,0.3"},
      {"--id", "1", "--position", "0,0,1", "--field", "volumetric", "--semi-axes", "0.1,0.2"},
  };
  for (const std::vector<const char*>& args : bad) {
    bool threw = false;
    try {
      parse(args);
    } catch (const std::invalid_argument&) {
      threw = true;
    }
    if (!threw) {
      std::fprintf(stderr, "accepted: %s %s\n", args[0], args.size() > 1 ? args[1] : "");
      fail();
    }
  }
}

void process_exit_codes(void**) {
  dmpfield::test::Run run = dmpfield::test::run_to_exit("obstacle-send", {"--id", "1"});
  assert_int_equal(run.exit_code, 2);
  assert_true(run.error_output.find("--position") != std::string::npos);
  run = dmpfield::test::run_to_exit("obstacle-send", {"--wat"});
  assert_int_equal(run.exit_code, 2);
  run = dmpfield::test::run_to_exit(
      "obstacle-send", {"--id", "1", "--position", "0,0,1", "--rate", "100", "--duration", "0.05",
                        "--lcm-url", "memq://"});
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(run.error_output.c_str(), "");
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(full_options),
    cmocka_unit_test(defaults_and_removal),
    cmocka_unit_test(every_field_and_semi_axes),
    cmocka_unit_test(position_moves_with_elapsed_time),
    cmocka_unit_test(bad_options_throw),
    cmocka_unit_test(process_exit_codes))
// clang-format on
