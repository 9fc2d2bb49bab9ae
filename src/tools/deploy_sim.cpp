// deploy_sim: batch runs of a scenario without a ROS master.
//
//   deploy_sim --scenario FILE [--out DIR] [--duration S] [--threads N] [--set key=value ...]
//              [--export-only] [--profile] [--quiet]
//
// Exit codes: 0 finished, 2 configuration error, 3 paused by the numerical guard or refused
// (e.g. time step above the stability limit), 130 interrupted (SIGINT/SIGTERM; outputs valid).
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/contact/contact_model.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/geometry/mesh_measures.hpp"
#include "inflatable_deployment/core/output/run_recorder.hpp"
#include "inflatable_deployment/core/output/vtk.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/session.hpp"

namespace {

using namespace inflatable_deployment::core;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_interrupted = 0;
void onSignal(int) { g_interrupted = 1; }

struct Options {
  std::string scenario;
  std::string out;
  std::vector<ScenarioOverride> overrides;
  bool export_only = false;
  bool profile = false;
  bool quiet = false;
};

const char* kUsage =
    "usage: deploy_sim --scenario FILE [--out DIR] [--duration S] [--threads N] [--set key=value ...]\n"
    "                  [--export-only] [--profile] [--quiet]\n";

Options parseArguments(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) throw ConfigError(name, "", "a value after " + std::string(name));
      return argv[++i];
    };
    if (arg == "--scenario") o.scenario = value("--scenario");
    else if (arg == "--out") o.out = value("--out");
    else if (arg == "--duration") o.overrides.push_back({"integrator.duration_s", value("--duration")});
    else if (arg == "--threads") o.overrides.push_back({"integrator.threads", value("--threads")});
    else if (arg == "--set") o.overrides.push_back(parseOverride(value("--set")));
    else if (arg == "--export-only") o.export_only = true;
    else if (arg == "--profile") o.profile = true;
    else if (arg == "--quiet") o.quiet = true;
    else if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      throw ConfigError("argument", arg, "one of --scenario --out --duration --threads --set --export-only --profile --quiet");
    }
  }
  if (o.scenario.empty()) throw ConfigError("--scenario", "", "a scenario YAML file");
  return o;
}

std::string formatSeconds(double s) {
  std::ostringstream out;
  if (!std::isfinite(s) || s < 0) return "?";
  if (s >= 3600) out << static_cast<int>(s / 3600) << "h" << std::setw(2) << std::setfill('0') << static_cast<int>(s / 60) % 60 << "m";
  else if (s >= 60) out << static_cast<int>(s / 60) << "m" << std::setw(2) << std::setfill('0') << static_cast<int>(s) % 60 << "s";
  else out << std::fixed << std::setprecision(1) << s << "s";
  return out.str();
}

// One progress line: a bar on a terminal (redrawn in place), plain periodic lines otherwise.
class Progress {
 public:
  Progress(double duration, bool quiet) : duration_(duration), quiet_(quiet), tty_(::isatty(STDOUT_FILENO)) {}
  void update(const State& s, double wall, bool force = false) {
    if (quiet_) return;
    const double since = wall - last_;
    if (!force && since < (tty_ ? 0.2 : 5.0)) return;
    last_ = wall;
    const double fraction = std::min(1.0, s.time_s / duration_);
    const double rtf = wall > 0 ? s.time_s / wall : 0.0;
    const double eta = fraction > 0 ? wall * (1.0 - fraction) / fraction : -1.0;
    std::ostringstream line;
    line << "t = " << std::fixed << std::setprecision(4) << s.time_s << " / " << duration_ << " s  " << std::setprecision(1)
         << std::setw(5) << 100.0 * fraction << " %  RTF " << std::scientific << std::setprecision(2) << rtf << "  ETA "
         << formatSeconds(eta) << "  steps " << s.steps;
    if (tty_) {
      const int width = 30;
      const int filled = static_cast<int>(fraction * width);
      std::cout << "\r[" << std::string(static_cast<size_t>(filled), '#') << std::string(static_cast<size_t>(width - filled), '.')
                << "] " << line.str() << std::flush;
    } else {
      std::cout << line.str() << std::endl;
    }
  }
  void finish() {
    if (!quiet_ && tty_) std::cout << "\n";
  }

 private:
  double duration_;
  bool quiet_;
  bool tty_;
  double last_ = -1e9;
};

int exportOnly(const Scenario& scenario, const Options& o) {
  const Assembly assembly = buildAssembly(scenario);
  const std::string dir = o.out.empty() ? "out/" + scenario.name + "/export" : o.out;
  output::exportConfigurations(assembly, dir);
  std::cout << "scenario " << scenario.name << ": " << assembly.numNodes() << " nodes, " << assembly.numTriangles()
            << " triangles, " << assembly.compartments.size() << " compartments, " << assembly.hinges.size() << " hinges, "
            << assembly.cables.size() << " cables, " << assembly.ties.size() << " ties\n";
  // Contact thickness and the search radius of the closest-pair check from the contact rules.
  const contact::ContactModel contact_model = contact::ContactModel::resolve(scenario.contact, assembly);
  std::cout << contact_model.describe() << "\n";
  printFoldReports(std::cout, foldReports(assembly, std::max(contact_model.mean_edge_m, 4.0 * contact_model.thickness_m)));
  std::cout << "wrote " << dir << "/{unstressed,folded}.{vtp,dxf}\n";
  return 0;
}

int run(const Scenario& scenario, const Options& o) {
  const auto wall_start = Clock::now();
  auto wall = [&] { return std::chrono::duration<double>(Clock::now() - wall_start).count(); };
  DeploymentSession session(scenario);
  const std::string dir = o.out.empty() ? "out/" + scenario.name : o.out;
  RunRecorder recorder(session.model(), dir);
  const double build_s = wall();
  if (!o.quiet)
    std::cout << "scenario " << scenario.name << ": " << session.model().numNodes() << " nodes, "
              << session.model().numTriangles() << " triangles, dt " << std::scientific << std::setprecision(3)
              << session.timeStep() << " s (limit " << session.stableTimeStep() << " s), duration "
              << std::defaultfloat << scenario.integrator.duration_s << " s, outputs in " << dir << " (built in "
              << std::fixed << std::setprecision(2) << build_s << " s), threads " << session.threads()
              << (session.termSplit() ? " (terms split over two)" : "") << std::defaultfloat << std::endl;
  if (!o.quiet && scenario.integrator.relaxation_steps > 0) {
    const DeploymentSession::Relaxation& r = session.relaxation();
    std::cout << "initial relaxation: " << r.steps << " steps, " << r.peaks << " kinetic-energy peaks, "
              << (r.converged ? "converged" : "not converged (integrator.relaxation_steps reached)") << ", strain energy "
              << r.strain_after_j << " J" << (r.reason.empty() ? "" : ", paused: " + r.reason) << std::endl;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  Progress progress(scenario.integrator.duration_s, o.quiet);
  RunInfo info;
  info.threads = session.threads();
  info.term_split = session.termSplit();
  recorder.record(session.state(), true);
  recorder.writeSummary(session.state(), info);
  double next_summary = 2.0;
  int code = 0;
  while (true) {
    if (g_interrupted) {
      info.status = "interrupted";
      code = 130;
      break;
    }
    if (session.finished()) {
      info.status = "finished";
      info.finished = true;
      break;
    }
    if (!session.step()) {
      info.status = "paused: " + session.state().pause.reason;
      code = 3;
      break;
    }
    recorder.record(session.state());
    const double w = wall();
    progress.update(session.state(), w);
    if (w >= next_summary) {  // keep summary.json current for interrupted runs
      info.wall_time_s = w;
      info.profile = session.profile();
      recorder.writeSummary(session.state(), info);
      next_summary = w + 2.0;
    }
  }
  recorder.record(session.state(), true);
  info.wall_time_s = wall();
  info.profile = session.profile();
  recorder.writeSummary(session.state(), info);
  progress.update(session.state(), info.wall_time_s, true);
  progress.finish();
  if (code == 3) std::cerr << "deploy_sim: run paused by the numerical guard: " << session.state().pause.reason << "\n";
  if (code == 130) std::cerr << "deploy_sim: interrupted at t = " << session.state().time_s << " s; outputs in " << dir << " are valid\n";
  if (!o.quiet) {
    std::cout << "status " << info.status << ": " << session.state().steps << " steps in " << std::fixed << std::setprecision(2)
              << info.wall_time_s << " s wall, simulated " << std::setprecision(4) << session.state().time_s << " s"
              << std::defaultfloat << "; summary " << dir << "/summary.json\n";
  }
  if (o.profile) {
    double total = 0.0;
    for (const auto& p : info.profile) total += p.seconds;
    if (info.term_split) {
      std::cout << "profile (share of both threads' time in the step; * assigned to the second thread; the split switched "
                << session.termSplitSwitches() << " times by its measurements):\n";
    } else {
      std::cout << "profile (share of the step):\n";
    }
    for (const auto& p : info.profile)
      std::cout << (p.second_thread ? "* " : "  ") << std::left << std::setw(16) << p.name << std::right << std::fixed
                << std::setprecision(3) << std::setw(9) << p.seconds << " s " << std::setprecision(1) << std::setw(6)
                << (total > 0 ? 100.0 * p.seconds / total : 0.0) << " %\n";
    const ContactDiagnostics& c = session.state().contact;
    const long long steps = session.state().steps;
    std::cout << std::defaultfloat << "contact lists: " << c.list_rebuilds << " rebuilds, " << c.near_list_rebuilds
              << " near rebuilds over " << steps << " steps";
    if (c.list_rebuilds > 0 && c.near_list_rebuilds > 0) {
      std::cout << " (one per " << std::setprecision(3) << static_cast<double>(steps) / static_cast<double>(c.list_rebuilds) << " and "
                << static_cast<double>(steps) / static_cast<double>(c.near_list_rebuilds) << " steps)" << std::setprecision(6);
    }
    std::cout << "\n";
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  // Idle OpenMP threads sleep instead of spinning (before the runtime starts): on a shared or
  // small machine spinning workers made 2 threads up to 14x slower than 1 (docs/PERFORMANCE.md).
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
  try {
    const Options options = parseArguments(argc, argv);
    const Scenario scenario = loadScenarioFile(options.scenario, options.overrides);
    return options.export_only ? exportOnly(scenario, options) : run(scenario, options);
  } catch (const ConfigError& e) {
    std::cerr << "deploy_sim: configuration error: " << e.what() << "\n";
    return 2;
  } catch (const NumericalError& e) {
    std::cerr << "deploy_sim: refused: " << e.what() << "\n";
    return 3;
  } catch (const Error& e) {
    std::cerr << "deploy_sim: error: " << e.what() << "\n";
    return 3;
  }
}
