// Every program of build/bin answers --help (usage on stdout, exit code 0) and refuses a bogus
// argument with one line naming it and the usage (exit code 2). `cmake --install` into a prefix
// gives programs that find their files there (share/dmpfield), run from another folder.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::test::Run;
using dmpfield::test::ScratchDir;

const char* const kPrograms[] = {"dmp-bench",   "dmp-planner",   "iiwa-sim", "dmp-monitor",
                                 "dmp-rollout", "obstacle-send", "iiwa-kin"};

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
  for (const std::string program : kPrograms) {
    const ScratchDir scratch;
    const Run run = dmpfield::test::run_program(scratch, bin(program), {"--help"});
    expect_exit(run, 0, program + " --help");
    ASSERT_CONTAINS(run.out, "usage: " + program);
    assert_true(run.err.empty());
  }
}

void every_program_rejects_a_bogus_argument(void**) {
  for (const std::string program : kPrograms) {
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

  // The simulator (default sim.yaml and its URDF) and the planner (default URDF) start and run
  // until SIGTERM (exit code 0), on LCM's in-process provider.
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"iiwa-sim", "--lcm-url", "memq://"},
        std::vector<std::string>{"dmp-planner", "--config", share + "/iiwa_6dof_obstacle.yaml",
                                 "--lcm-url", "memq://"}}) {
    std::vector<std::string> args = {"--preserve-status", "--signal=TERM", "2",
                                     programs + command[0]};
    args.insert(args.end(), command.begin() + 1, command.end());
    const Run run = dmpfield::test::run_program(scratch, "timeout", args, cwd);
    expect_exit(run, 0, command[0]);
  }
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(every_program_answers_help),
                   cmocka_unit_test(every_program_rejects_a_bogus_argument),
                   cmocka_unit_test(installed_programs_find_their_files))
