// SPDX-License-Identifier: BSD-3-Clause
// The scenario benchmark dmp-scenarios on small counts: every family x method is in the report,
// the counts add up, the rates are rates, the same seed gives the same report and another seed
// other scenarios, the sweep runs once per value and bad command lines exit 2. Scores (success
// rates, clearances) are the benchmark's output, not asserted here.
#include <cmath>
#include <string>
#include <vector>

#include "dmp_scenarios/scenarios.hpp"
#include "test_support.hpp"

namespace {

namespace sc = dmpfield::scenarios;

sc::Options small(long long count, std::uint64_t seed) {
  sc::Options o;
  o.count = count;
  o.seed = seed;
  o.iiwa_config = dmpfield::test::repo_root() + "/config/iiwa_6dof.yaml";
  return o;
}

sc::Options offline(long long count, std::uint64_t seed) {
  sc::Options o = small(count, seed);
  o.families = {sc::Family::kOne, sc::Family::kMulti, sc::Family::k3d, sc::Family::kMoving,
                sc::Family::kTrap};
  return o;
}

void in_unit_interval(double rate) {
  assert_false(std::isnan(rate));
  assert_true(rate >= 0.0 && rate <= 1.0);
}

void check_structure(const sc::Report& report, const sc::Options& o) {
  assert_int_equal(report.runs.size(), o.sweep_key.empty() ? 1 : o.sweep_values.size());
  for (const sc::Run& run : report.runs) {
    assert_int_equal(run.families.size(), o.families.size());
    for (std::size_t f = 0; f < o.families.size(); ++f) {
      const sc::FamilyResult& fr = run.families[f];
      assert_true(fr.family == o.families[f]);
      assert_int_equal(fr.generated, o.count);
      assert_true(fr.excluded >= 0 && fr.excluded <= fr.generated);
      // Every scenario left out is counted under one reason; only the iiwa family has the
      // reasons of the arm.
      long long by_reason = 0;
      for (int e = 0; e < sc::kExclusions; ++e) {
        assert_true(fr.excluded_by[e] >= 0);
        by_reason += fr.excluded_by[e];
        if (fr.family != sc::Family::kIiwa && e != 0) assert_int_equal(fr.excluded_by[e], 0);
      }
      assert_int_equal(by_reason, fr.excluded);
      assert_int_equal(fr.cells.size(), o.methods.size());
      for (std::size_t k = 0; k < o.methods.size(); ++k) {
        const sc::Cell& c = fr.cells[k];
        assert_true(c.method == o.methods[k]);
        assert_int_equal(c.runs, fr.generated - fr.excluded);
        assert_int_equal(c.reached + c.collided + c.stalled + c.timeout + c.error, c.runs);
        assert_true(c.goal_blocked >= 0 && c.goal_blocked <= c.stalled);
        // --diagnose classifies every iiwa run that did not reach the goal, once.
        long long classified = 0;
        for (long long d : c.diagnosis) {
          assert_true(d >= 0);
          classified += d;
        }
        const bool diagnosed = o.diagnose && fr.family == sc::Family::kIiwa;
        assert_int_equal(classified, diagnosed ? c.runs - c.reached : 0);
        assert_int_equal(c.min_clearance.size(), c.runs);
        assert_int_equal(c.path_ratio.size(), c.runs);
        assert_int_equal(c.max_acceleration.size(), c.runs);
        if (c.runs > 0) {
          const double n = static_cast<double>(c.runs);
          for (long long part : {c.reached, c.collided, c.stalled, c.timeout, c.error}) {
            in_unit_interval(static_cast<double>(part) / n);
          }
        }
        for (double ratio : c.path_ratio) assert_true(std::isfinite(ratio) && ratio >= 0.0);
        for (double a : c.max_acceleration) assert_true(std::isfinite(a) && a >= 0.0);
        assert_true(c.seconds >= 0.0);
      }
    }
  }
}

void every_family_and_method_is_reported(void**) {
  const sc::Options o = offline(6, 1);
  const sc::Report report = sc::run(o);
  check_structure(report, o);
  // The exact head-on case is scenario 0 of family one: traced for every method.
  assert_true(report.head_on.present);
  assert_int_equal(report.head_on.paths.size(), o.methods.size());
  for (const std::vector<double>& path : report.head_on.paths) assert_true(path.size() >= 4);
  const std::string json = sc::to_json(report);
  for (sc::Family f : o.families) {
    assert_true(json.find("\"family\": \"" + std::string(sc::to_string(f)) + "\"") !=
                std::string::npos);
  }
  for (dmpfield::FieldType m : o.methods) {
    assert_true(json.find("\"method\": \"" + std::string(dmpfield::to_string(m)) + "\"") !=
                std::string::npos);
  }
  assert_true(json.find("time_per_rollout_us") != std::string::npos);
  assert_true(sc::to_json(report, false).find("time_per_rollout_us") == std::string::npos);
}

void iiwa_family_runs_the_planner(void**) {
  sc::Options o = small(3, 1);
  o.families = {sc::Family::kIiwa};
  const sc::Report report = sc::run(o);
  check_structure(report, o);
}

void iiwa_diagnosis_has_a_line_per_run_not_reached(void**) {
  sc::Options o = small(3, 1);
  o.families = {sc::Family::kIiwa};
  o.methods = {dmpfield::FieldType::kDynamic};
  o.diagnose = true;
  const sc::Report report = sc::run(o);
  check_structure(report, o);
  const sc::FamilyResult& f = report.runs[0].families[0];
  long long lines = 0;
  for (std::size_t at = f.diagnosis.find("diagnose iiwa #"); at != std::string::npos;
       at = f.diagnosis.find("diagnose iiwa #", at + 1)) {
    ++lines;
  }
  assert_int_equal(lines, f.cells[0].runs - f.cells[0].reached);
  assert_true(sc::to_table(report).find("diagnosis dynamic:") != std::string::npos);
}

void same_seed_same_report_other_seed_other_scenarios(void**) {
  const sc::Options o = offline(5, 7);
  const std::string a = sc::to_json(sc::run(o), false);
  const std::string b = sc::to_json(sc::run(o), false);
  assert_string_equal(a.c_str(), b.c_str());
  const sc::Report first = sc::run(o);
  const sc::Report other = sc::run(offline(5, 8));
  for (std::size_t f = 0; f < first.runs[0].families.size(); ++f) {
    assert_true(first.runs[0].families[f].fingerprint != other.runs[0].families[f].fingerprint);
  }
}

void sweep_runs_once_per_value(void**) {
  sc::Options o = offline(3, 1);
  o.families = {sc::Family::kOne};
  o.methods = {dmpfield::FieldType::kDynamic};
  o.sweep_key = "lambda";
  o.sweep_values = {1.0, 100.0};
  const sc::Report report = sc::run(o);
  check_structure(report, o);
  assert_true(report.runs[0].sweep_value == 1.0 && report.runs[1].sweep_value == 100.0);
  assert_true(sc::to_json(report).find("\"sweep_key\": \"lambda\"") != std::string::npos);
}

int run_main(std::vector<const char*> args) {
  args.insert(args.begin(), "dmp-scenarios");
  return sc::main(static_cast<int>(args.size()), args.data());
}

void bad_command_lines_exit_2(void**) {
  assert_int_equal(run_main({"--bogus"}), 2);
  assert_int_equal(run_main({"--count", "0"}), 2);
  assert_int_equal(run_main({"--family", "square"}), 2);
  assert_int_equal(run_main({"--method", "magic"}), 2);
  assert_int_equal(run_main({"--sweep", "lambda"}), 2);
  assert_int_equal(run_main({"--sweep", "nokey=1,2"}), 2);
  assert_int_equal(run_main({"--sweep", "lambda=1,x"}), 2);
  // A value the obstacle rejects (beta >= 1), before anything runs.
  assert_int_equal(run_main({"--count", "1", "--family", "one", "--sweep", "beta=0.5"}), 2);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(cmocka_unit_test(every_family_and_method_is_reported),
                   cmocka_unit_test(iiwa_family_runs_the_planner),
                   cmocka_unit_test(iiwa_diagnosis_has_a_line_per_run_not_reached),
                   cmocka_unit_test(same_seed_same_report_other_seed_other_scenarios),
                   cmocka_unit_test(sweep_runs_once_per_value),
                   cmocka_unit_test(bad_command_lines_exit_2))
// clang-format on
