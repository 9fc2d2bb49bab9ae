/// summary.json against the CSV histories of the same run: deploy_sim on the validation tube for
/// 0.2 s (past the passage's opening at 0.085 s and the tube's first reaching its length at
/// 0.156 s). The deployment measure against the tip centroids, deployed_at_s against the first
/// row within 0.5 % of the design length (the config's 0.2 m), the passage's opening time
/// against the hinge's deflection and the downstream compartment's inflow, and every final value
/// (pressures, angles, energies, contact totals) against the last rows.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"

namespace {

const std::string kScenario = std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml";
// From config/tube_validation.yaml (the test's reference values, not the run's).
constexpr double kDesignLength = 0.200;          // members[0].length_m [m]
constexpr double kAmbient = 1030.0;              // gas.ambient_pressure_pa [Pa]
constexpr double kInitialIncluded = 40.0;        // members[0].fold.included_angle_deg [deg]
constexpr double kClosedDeflection = 120.0;      // passages[0].closed_deflection_deg [deg]
constexpr double kDuration = 0.2;                // --duration [s]
// The files hold 10 significant digits (run_recorder.cpp): two values printed from the same
// double agree exactly; values computed apart agree to 1e-9 relative.
constexpr double kPrinted = 1e-9;

/// A unique directory for this process, removed with it.
struct TempDir {
  std::string path;
  TempDir() {
    char name[] = "/tmp/idp_summary_histories_XXXXXX";
    const char* made = ::mkdtemp(name);
    if (made) path = made;
  }
  ~TempDir() {
    std::error_code ignored;
    if (!path.empty()) std::filesystem::remove_all(path, ignored);
  }
};

/// Runs deploy_sim with `args`; its output to `log`. Returns the exit code, or -1 after killing
/// it if it takes longer than `timeout_s` (a hang fails the test instead of stalling it).
int runDeploySim(const std::vector<std::string>& args, const std::string& log, double timeout_s) {
  const int code = idp_test::waitChild(idp_test::startChild(IDP_DEPLOY_SIM, args, log), timeout_s);
  return code == idp_test::kChildTimedOut ? -1 : code;
}

/// One CSV: the header's column names and every row as text fields.
struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return static_cast<int>(c);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double number(std::size_t row, const std::string& name) const { return std::stod(rows[row][static_cast<std::size_t>(column(name))]); }
  const std::string& text(std::size_t row, const std::string& name) const { return rows[row][static_cast<std::size_t>(column(name))]; }
  /// The rows whose `key` column is `value` (a compartment, hinge or member), in order.
  std::vector<std::size_t> where(const std::string& key, const std::string& value) const {
    std::vector<std::size_t> out;
    for (std::size_t r = 0; r < rows.size(); ++r)
      if (text(r, key) == value) out.push_back(r);
    return out;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, ',')) fields.push_back(field);
  return fields;
}

Csv readCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) {
    ADD_FAILURE() << "cannot read " << path;
    return csv;
  }
  csv.columns = split(line);
  while (std::getline(in, line)) {
    csv.rows.push_back(split(line));
    EXPECT_EQ(csv.rows.back().size(), csv.columns.size()) << path << ": '" << line << "'";
  }
  return csv;
}

void expectRelative(double actual, double expected, double relative, const std::string& what) {
  EXPECT_NEAR(actual, expected, relative * std::max(std::abs(expected), 1e-300)) << what;
}

}  // namespace

TEST(SummaryHistories, SummaryAgreesWithTheHistoriesItComesFrom) {
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  const std::string out = dir.path + "/run";
  // 1.5 s of wall time on one core measured; 120 s before it counts as hung.
  const int code = runDeploySim({"--scenario", kScenario, "--out", out, "--duration", "0.2", "--quiet"}, dir.path + "/log", 120.0);
  ASSERT_EQ(code, 0) << std::ifstream(dir.path + "/log").rdbuf();
  const YAML::Node summary = YAML::LoadFile(out + "/summary.json");
  const Csv members = readCsv(out + "/members.csv"), tips = readCsv(out + "/tips.csv"), hinges = readCsv(out + "/hinges.csv"),
            compartments = readCsv(out + "/compartments.csv"), energy = readCsv(out + "/energy.csv"),
            contact = readCsv(out + "/contact.csv");
  ASSERT_GT(members.rows.size(), 300u);  // every 0.5 ms over 0.2 s

  // The run: finished at the duration, within one step; steps x dt is the time.
  EXPECT_EQ(summary["status"].as<std::string>(), "finished");
  const double dt = summary["time_step_s"].as<double>(), t_end = summary["simulated_time_s"].as<double>();
  EXPECT_GE(t_end, kDuration - 1e-9 * kDuration);
  EXPECT_LT(t_end, kDuration + dt);
  expectRelative(summary["steps"].as<double>() * dt, t_end, 1e-8, "steps x dt");  // dt printed to 10 digits, times 2e4 steps
  EXPECT_EQ(energy.number(energy.rows.size() - 1, "time_s"), t_end);  // the last row is the final state

  // The tube's measure is the distance from the fixed base ring's centroid (the origin: base at
  // [0, 0, 0]) to the tip ring's centroid, tips.csv.
  const std::vector<std::size_t> tube = members.where("member", "tube"), tip = tips.where("member", "tube");
  ASSERT_EQ(tube.size(), tip.size());
  for (std::size_t q = 0; q < tube.size(); ++q) {
    const double x = tips.number(tip[q], "x_m"), y = tips.number(tip[q], "y_m"), z = tips.number(tip[q], "z_m");
    expectRelative(members.number(tube[q], "measure"), std::sqrt(x * x + y * y + z * z), 3 * kPrinted, "row " + std::to_string(q));
  }
  const YAML::Node member = summary["members"]["tube"];
  EXPECT_NEAR(member["design_length_m"].as<double>(), kDesignLength, kPrinted * kDesignLength);
  EXPECT_EQ(member["deployed_length_m"].as<double>(), members.number(tube.back(), "measure"));
  // deployed_at_s: the first row within 0.5 % of the design length, by the tip centroids.
  double first_within = -1.0;
  for (std::size_t q = 0; q < tip.size() && first_within < 0.0; ++q) {
    const double x = tips.number(tip[q], "x_m"), y = tips.number(tip[q], "y_m"), z = tips.number(tip[q], "z_m");
    if (std::abs(std::sqrt(x * x + y * y + z * z) - kDesignLength) <= 0.005 * kDesignLength) first_within = tips.number(tip[q], "time_s");
  }
  ASSERT_GT(first_within, 0.0) << "the tube never came within 0.5 % of its length in 0.2 s";
  ASSERT_TRUE(member["deployed_at_s"].IsScalar()) << "deployed_at_s is null";
  EXPECT_EQ(member["deployed_at_s"].as<double>(), first_within);

  // The passage opens once the hinge's deflection falls below closed_deflection_deg: its opening
  // time lies between the last row still at or above it and the first row below it, and before
  // it no gas reaches tube_1 (no valve of its own), after it gas does.
  const double opened = summary["passages"]["fold_passage"]["opened_at_s"].as<double>();
  const std::vector<std::size_t> hinge = hinges.where("hinge", "tube_hinge_0");
  std::size_t first_open = hinge.size();
  for (std::size_t q = 0; q < hinge.size(); ++q) {
    if (hinges.number(hinge[q], "deflection_deg") < kClosedDeflection) {
      first_open = q;
      break;
    }
  }
  ASSERT_LT(first_open, hinge.size());
  ASSERT_GT(first_open, 0u);
  const double t0 = hinges.number(hinge[first_open - 1], "time_s"), t1 = hinges.number(hinge[first_open], "time_s");
  EXPECT_GT(opened, t0);
  EXPECT_LE(opened, t1);
  // Closer: the linear interpolation of the deflection between those rows crosses 120 deg within
  // two steps of the opening time (the passage law reads x(t) at the start of a step, the rows
  // are 52 steps apart and the deflection's rate changes by a few % over them; measured 2.1e-6 s,
  // 0.2 dt).
  const double d0 = hinges.number(hinge[first_open - 1], "deflection_deg"), d1 = hinges.number(hinge[first_open], "deflection_deg");
  EXPECT_NEAR(opened, t0 + (d0 - kClosedDeflection) / (d0 - d1) * (t1 - t0), 2.0 * dt);
  const std::vector<std::size_t> downstream = compartments.where("compartment", "tube_1");
  const double residual = compartments.number(downstream.front(), "gas_mass_kg");
  bool first_after = true;
  for (std::size_t r : downstream) {
    const double t = compartments.number(r, "time_s");
    if (t < opened) {
      EXPECT_EQ(compartments.number(r, "mass_flow_in_kg_s"), 0.0) << "t = " << t;
      EXPECT_EQ(compartments.number(r, "mass_flow_out_kg_s"), 0.0) << "t = " << t;
      EXPECT_EQ(compartments.number(r, "gas_mass_kg"), residual) << "t = " << t;
    } else if (t > opened + dt && first_after) {
      EXPECT_GT(compartments.number(r, "mass_flow_in_kg_s"), 0.0) << "t = " << t;  // from the pressurised tube_0
      first_after = false;
    }
  }
  EXPECT_FALSE(first_after);
  EXPECT_GT(compartments.number(downstream.back(), "gas_mass_kg"), 10.0 * residual);

  // Final compartments: the last row of each.
  for (const std::string name : {"tube_0", "tube_1"}) {
    const YAML::Node c = summary["compartments"][name];
    const std::size_t last = compartments.where("compartment", name).back();
    EXPECT_EQ(c["final_pressure_pa"].as<double>(), compartments.number(last, "pressure_pa")) << name;
    expectRelative(c["final_gauge_pressure_pa"].as<double>(), compartments.number(last, "pressure_pa") - kAmbient, kPrinted, name);
    EXPECT_EQ(c["final_temperature_k"].as<double>(), compartments.number(last, "temperature_k")) << name;
    EXPECT_EQ(c["final_gas_mass_kg"].as<double>(), compartments.number(last, "gas_mass_kg")) << name;
    EXPECT_EQ(c["final_volume_m3"].as<double>(), compartments.number(last, "volume_m3")) << name;
    EXPECT_GT(c["final_gauge_pressure_pa"].as<double>(), 20000.0) << name;  // inflated: the run did something
  }
  // Hinge angles: the first row is the fold's 40 deg, the last the final angle.
  const YAML::Node h = summary["hinges"]["tube_hinge_0"];
  EXPECT_NEAR(h["initial_included_angle_deg"].as<double>(), kInitialIncluded, 1e-6);
  EXPECT_EQ(h["initial_included_angle_deg"].as<double>(), hinges.number(hinge.front(), "included_angle_deg"));
  EXPECT_EQ(h["final_included_angle_deg"].as<double>(), hinges.number(hinge.back(), "included_angle_deg"));
  // Energies and the balance: the last row.
  const std::size_t e = energy.rows.size() - 1;
  const YAML::Node books = summary["energy"];
  const std::map<std::string, std::string> energy_columns = {
      {"kinetic_j", "kinetic_j"},         {"strain_j", "strain_j"},         {"contact_j", "contact_j"},
      {"external_work_j", "external_work_j"}, {"dissipated_j", "dissipated_j"}, {"gas_internal_j", "gas_internal_j"},
      {"numerical_dissipated_j", "numerical_dissipated_j"}};
  for (const auto& [key, column] : energy_columns) EXPECT_EQ(books[key].as<double>(), energy.number(e, column)) << key;
  EXPECT_EQ(summary["energy_balance_relative_error"].as<double>(), energy.number(e, "balance_relative_error"));
  // Contact totals: the last row.
  const std::size_t k = contact.rows.size() - 1;
  EXPECT_EQ(summary["crossings"].as<long long>(), std::stoll(contact.text(k, "crossings_total")));
  EXPECT_EQ(summary["fold_overs"].as<long long>(), std::stoll(contact.text(k, "fold_overs_total")));
  EXPECT_EQ(summary["collisions"].as<long long>(), std::stoll(contact.text(k, "collisions_total")));
  EXPECT_EQ(summary["impact_zone_nodes"].as<long long>(), std::stoll(contact.text(k, "zone_nodes_total")));
  EXPECT_EQ(summary["max_penetration_m"].as<double>(), contact.number(k, "max_penetration_m"));
  EXPECT_EQ(summary["min_gap_m"].as<double>(), contact.number(k, "min_gap_m"));
  std::printf("opened at %.9g s (rows %.9g, %.9g); deployed at %.9g s; final %.6g / %.6g Pa\n", opened, t0, t1, first_within,
              summary["compartments"]["tube_0"]["final_pressure_pa"].as<double>(),
              summary["compartments"]["tube_1"]["final_pressure_pa"].as<double>());
}
