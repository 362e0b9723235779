// SPDX-License-Identifier: BSD-3-Clause
// Every program of build/bin answers --help (usage on stdout, exit code 0) and --version (its
// name and the version of CMakeLists.txt, exit code 0), and so does every tools/ program; each
// program refuses a bogus argument with one line naming it and the usage (exit code 2). `cmake
// --install` into a prefix gives programs that find their files there (share/dmpfield), run from
// another folder.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "child_process.hpp"
#include "dmpfield/version.hpp"
#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::test::Run;
using dmpfield::test::ScratchDir;

// The benchmarks dmp-bench and dmp-scenarios are built in the Release build only.
const std::vector<std::string> kPrograms = {
#if DMPFIELD_WITH_BENCHMARKS
    "dmp-bench",   "dmp-scenarios",
#endif
    "dmp-planner", "iiwa-sim",      "dmp-monitor", "dmp-rollout", "obstacle-send",
    "goal-send",   "iiwa-kin",      "dmp-logger",  "dmp-replay",  "dmp-learn"};

std::string bin(const std::string& program) {
  return dmpfield::test::environment("DMPFIELD_BIN") + "/" + program;
}

void expect_exit(const Run& run, int code, const std::string& what) {
  if (run.code != code) {
    std::fprintf(stderr, "%s: exit %d, expected %d; stdout: %s\nstderr: %s\n", what.c_str(),
                 run.code, code, run.out.c_str(), run.err.c_str());
    fail();
  }
}

void every_program_answers_help(void**) {
  for (const std::string& program : kPrograms) {
    const ScratchDir scratch;
    const Run run = dmpfield::test::run_program(scratch, bin(program), {"--help"});
    expect_exit(run, 0, program + " --help");
    ASSERT_CONTAINS(run.out, "usage: " + program);
    assert_true(run.err.empty());
  }
}

// The tools/ programs (scripts); tools/version is where they read the version from.
const char* const kTools[] = {"config-docs",    "demo",   "docs",  "drake-sim", "fuzz",
                              "keygen",         "launch", "lock",  "netns-run", "plot",
                              "plot-scenarios", "replay", "setup", "soak",      "spy",
                              "teach",          "test",   "view",  "version",   "spdx"};

void every_program_answers_version(void**) {
  const std::string version = dmpfield::kVersion;
  assert_true(version.find('.') != std::string::npos);
  for (const std::string& program : kPrograms) {
    const ScratchDir scratch;
    const Run run = dmpfield::test::run_program(scratch, bin(program), {"--version"});
    expect_exit(run, 0, program + " --version");
    assert_string_equal(run.out.c_str(), (program + " " + version + "\n").c_str());
    assert_true(run.err.empty());
  }
  for (const std::string tool : kTools) {
    const ScratchDir scratch;
    const std::string path = dmpfield::test::repo_path("tools/" + tool);
    const Run run = dmpfield::test::run_program(scratch, path, {"--version"});
    expect_exit(run, 0, "tools/" + tool + " --version");
    assert_string_equal(run.out.c_str(), ("tools/" + tool + " " + version + "\n").c_str());
  }
}

void every_program_rejects_a_bogus_argument(void**) {
  for (const std::string& program : kPrograms) {
    const ScratchDir scratch;
    const Run run = dmpfield::test::run_program(scratch, bin(program), {"--bogus-argument"});
    expect_exit(run, 2, program + " --bogus-argument");
    assert_true(run.out.empty());
    ASSERT_CONTAINS(run.err, program + ": ");
    ASSERT_CONTAINS(run.err, "--bogus-argument");
    ASSERT_CONTAINS(run.err, "usage: " + program);
    assert_true(run.err.find('\n') == run.err.size() - 1);  // one line
  }
}

// Every program that takes --key refuses a key file that is missing, too short or open to group or
// others, and a key with Drake's protocol: exit code 2, one line naming the file and the reason.
void keyed_programs_refuse_bad_key_files(void**) {
  const ScratchDir scratch;
  const auto key_file = [&scratch](const std::string& name, int size, int mode) {
    const std::string path = scratch.write(name, std::string(static_cast<std::size_t>(size), 'k'));
    std::filesystem::permissions(path, static_cast<std::filesystem::perms>(mode));
    return path;
  };
  const std::string open = key_file("open.key", 32, 0644);
  const std::string shorter = key_file("short.key", 16, 0600);
  const std::string good = key_file("good.key", 32, 0600);
  const std::string config = dmpfield::test::repo_path("config/iiwa_6dof.yaml");
  const std::vector<std::pair<std::string, std::vector<std::string>>> programs = {
      {"dmp-planner", {"--config", config, "--lcm-url", "memq://"}},
      {"iiwa-sim", {"--lcm-url", "memq://"}},
      {"dmp-monitor", {"--lcm-url", "memq://"}},
      {"obstacle-send", {"--id", "1", "--position", "0,0,1", "--lcm-url", "memq://"}},
      {"goal-send", {"--position", "0.4,0,0.8", "--lcm-url", "memq://"}}};
  for (const auto& [program, base] : programs) {
    const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
        {open, {"mode 0644", "group or others", "chmod 600"}},
        {shorter, {"16 bytes", "expected 32 to 4096", "tools/keygen"}},
        {scratch.file("none.key"), {"No such file"}}};
    for (const auto& [path, reasons] : cases) {
      std::vector<std::string> args = base;
      args.insert(args.end(), {"--key", path});
      const Run run = dmpfield::test::run_program(scratch, bin(program), args);
      expect_exit(run, 2, program + " --key " + path);
      ASSERT_CONTAINS(run.err, program + ": --key: key file '" + path + "'");
      for (const std::string& reason : reasons) ASSERT_CONTAINS(run.err, reason);
      assert_true(run.err.find('\n') == run.err.size() - 1);  // one line
    }
    if (program == "obstacle-send" || program == "goal-send") continue;
    std::vector<std::string> args = base;
    args.insert(args.end(), {"--key", good, "--protocol", "drake"});
    const Run run = dmpfield::test::run_program(scratch, bin(program), args);
    expect_exit(run, 2, program + " --key with --protocol drake");
    ASSERT_CONTAINS(run.err, "no field for a MAC");
  }
}

// Installs the build into a fresh prefix and runs the installed programs from another folder,
// without DMPFIELD_ROOT: each finds its defaults (URDF, sim.yaml) and the installed
// configurations in <prefix>/share/dmpfield.
void installed_programs_find_their_files(void**) {
  const ScratchDir scratch;
  const std::string prefix = scratch.file("prefix");
  const std::string build = dmpfield::test::environment("DMPFIELD_BIN") + "/..";
  const Run install = dmpfield::test::run_program(scratch, DMPFIELD_CMAKE_COMMAND,
                                                  {"--install", build, "--prefix", prefix});
  expect_exit(install, 0, "cmake --install");
  const std::string share = prefix + "/share/dmpfield";
  for (const char* file : {"sim.yaml", "robots/iiwa14.urdf", "seed_2d.yaml", "README.md"}) {
    assert_true(std::filesystem::is_regular_file(share + "/" + file));
  }
  unsetenv("DMPFIELD_ROOT");
  const std::string cwd = scratch.file("elsewhere");
  std::filesystem::create_directory(cwd);
  const std::string programs = prefix + "/bin/";

  const Run fk = dmpfield::test::run_program(scratch, programs + "iiwa-kin",
                                             {"fk", "--q", "0,0,0,0,0,0,0", "--json"}, cwd);
  expect_exit(fk, 0, "iiwa-kin fk");
  ASSERT_CONTAINS(fk.out, "\"position\"");

  const Run rollout = dmpfield::test::run_program(scratch, programs + "dmp-rollout",
                                                  {share + "/seed_2d.yaml", "--json"}, cwd);
  expect_exit(rollout, 0, "dmp-rollout seed_2d.yaml");
  assert_true(std::filesystem::is_regular_file(cwd + "/out/seed_2d.csv"));

  // The simulator (default sim.yaml and its URDF) and the planner (default URDF) start, catch
  // SIGTERM, and on it (sent to that process only, once it catches it; no wall-clock window)
  // finish their set-up and stop with exit code 0, on LCM's in-process provider.
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"iiwa-sim", "--lcm-url", "memq://"},
        std::vector<std::string>{"dmp-planner", "--config", share + "/iiwa_6dof_obstacle.yaml",
                                 "--lcm-url", "memq://"}}) {
    dmpfield::test::ChildProcess child(programs + command[0],
                                       std::vector<std::string>(command.begin() + 1, command.end()),
                                       false, cwd);
    if (!child.catches(SIGTERM, 60.0)) {
      std::fprintf(stderr, "%s does not catch SIGTERM\n", command[0].c_str());
      fail();
    }
    const int code = child.stop(60.0);
    if (code != 0) {
      std::fprintf(stderr, "%s: exit code %d after SIGTERM, expected 0\n", command[0].c_str(),
                   code);
      fail();
    }
  }
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(every_program_answers_help),
                   cmocka_unit_test(every_program_answers_version),
                   cmocka_unit_test(every_program_rejects_a_bogus_argument),
                   cmocka_unit_test(keyed_programs_refuse_bad_key_files),
                   cmocka_unit_test(installed_programs_find_their_files))
