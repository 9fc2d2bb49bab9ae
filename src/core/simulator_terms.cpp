/// @file simulator_terms.cpp
/// The Simulator's force terms: their registration and order (METHOD.md 8), their profile, and
/// running them in a step: prepare(), compute(), finish(), on one thread or in the term split
/// (simulator.hpp: the helper thread, its assignment and its measured mode). The steps themselves
/// are in simulator.cpp and simulator_implicit.cpp.
#include <algorithm>
#include <mutex>
#include <sstream>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/parallel.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "step_clock.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

/// Order of METHOD.md 8 by term name (see simulator.hpp).
int rankOf(const std::string& name) {
  if (name.find("gas") != std::string::npos || name.find("pressure") != std::string::npos) return 0;
  if (name.find("hinge") != std::string::npos) return 1;
  if (name == "membrane") return 3;
  if (name == "cable") return 4;
  if (name == "tie") return 5;
  if (name == "damping") return 6;
  if (name == "gravity") return 7;
  if (name.find("contact") != std::string::npos) return 8;
  return 2;
}

bool isStrain(const std::string& name) { return name == "membrane" || name == "cable" || name == "tie"; }
bool isContact(const std::string& name) { return name.find("contact") != std::string::npos; }

}  // namespace

void Simulator::addTerm(std::unique_ptr<ForceTerm> term) {
  if (!term) throw Error("Simulator::addTerm: null term");
  addSlot(std::move(term));
}

void Simulator::addSlot(std::unique_ptr<ForceTerm> term) {
  Slot slot;
  slot.rank = rankOf(term->name());
  slot.book = isStrain(term->name()) ? 0 : (isContact(term->name()) ? 1 : 2);
  slot.profile.name = term->name();
  slot.force.setZero(3, model_->numNodes());
  if (term->filtersUpdate()) x_unfiltered_.setZero(3, model_->numNodes());
  slot.term = std::move(term);
  // stable insertion by rank
  auto it = std::upper_bound(slots_.begin(), slots_.end(), slot.rank, [](int r, const Slot& s) { return r < s.rank; });
  const ForceTerm* before = slot.term->computesAfter();
  if (before) {
    // The term it reads must run before it: registered already, and ordered before it (an
    // insertion never reorders the slots already there).
    const auto b = std::find_if(slots_.begin(), it, [&](const Slot& s) { return s.term.get() == before; });
    if (b == it) {
      throw Error(std::string("Simulator::addTerm: term '") + slot.term->name() +
                  "' computes after a term that is not registered before it in the step's order");
    }
  }
  slots_.insert(it, std::move(slot));
  // The term split's groups (a term and the terms that compute after it, so each thread runs a
  // group's slots in slot order) and whether each may run on the worker (every term
  // standalone()): fixed once the terms are registered, so derived here, with the split's
  // scratch sized (no step allocates it).
  const std::size_t num_slots = slots_.size();
  balance_group_.resize(num_slots);
  balance_movable_.assign(num_slots, 1);
  for (std::size_t s = 0; s < num_slots; ++s) {
    balance_group_[s] = static_cast<int>(s);
    const ForceTerm* reads = slots_[s].term->computesAfter();
    for (std::size_t b = 0; reads && b < s; ++b) {
      if (slots_[b].term.get() == reads) balance_group_[s] = balance_group_[b];
    }
    if (!slots_[s].term->standalone()) balance_movable_[static_cast<std::size_t>(balance_group_[s])] = 0;  // on the caller
  }
  balance_load_.resize(num_slots);
  balance_order_.reserve(num_slots);
  worker_groups_.reserve(num_slots);
}

ForceTerm* Simulator::findTerm(const std::string& name) {
  for (Slot& slot : slots_) {
    if (name == slot.term->name()) return slot.term.get();
  }
  return nullptr;
}

std::vector<TermProfile> Simulator::profile() const {
  std::vector<TermProfile> out;
  for (const Slot& slot : slots_) {
    out.push_back(slot.profile);
    out.back().second_thread = slot.on_worker;
  }
  if (x_unfiltered_.size() > 0) out.push_back(filter_profile_);
  if (scheme_ != Scheme::Explicit) {
    out.push_back(jacobian_profile_);
    out.push_back(factor_profile_);
    out.push_back(solve_profile_);
  }
  out.push_back(update_profile_);
  return out;
}

void Simulator::resetProfile() {
  for (Slot& slot : slots_) slot.profile.seconds = 0, slot.profile.calls = 0;
  update_profile_.seconds = 0;
  update_profile_.calls = 0;
  filter_profile_.seconds = 0;
  filter_profile_.calls = 0;
  jacobian_profile_.seconds = solve_profile_.seconds = factor_profile_.seconds = 0;
  jacobian_profile_.calls = solve_profile_.calls = factor_profile_.calls = 0;
}

void Simulator::computeTerms(StepContext& ctx) {
  // Prepare (gas first), then every term into its own buffer. With the term split, the groups
  // assigned to the worker (all standalone()) are jobs from the start of the step, beside the
  // caller's prepare() and compute() of the others; the caller takes those left when it is done.
  if (!split_active_) {
    for (Slot& slot : slots_) prepareSlot(slot, ctx);
    for (Slot& slot : slots_) computeSlot(slot, ctx);
    return;
  }
  split_ctx_ = &ctx;
  split_error_slot_ = slots_.size();
  split_error_ = nullptr;
  const auto group_job = [](void* self, int job) {
    Simulator& sim = *static_cast<Simulator*>(self);
    const int group = sim.worker_groups_[static_cast<std::size_t>(job)];
    for (std::size_t s = 0; s < sim.slots_.size(); ++s) {
      if (sim.balance_group_[s] == group) sim.runSlot(s, true, *sim.split_ctx_);
    }
    for (std::size_t s = 0; s < sim.slots_.size(); ++s) {
      if (sim.balance_group_[s] == group) sim.runSlot(s, false, *sim.split_ctx_);
    }
  };
  worker_->runBeside(group_job, this, static_cast<int>(worker_groups_.size()), [&] {
    for (std::size_t s = 0; s < slots_.size(); ++s) {
      if (!slots_[s].on_worker) runSlot(s, true, ctx);
    }
    for (std::size_t s = 0; s < slots_.size(); ++s) {
      if (!slots_[s].on_worker) runSlot(s, false, ctx);
    }
  });
  split_ctx_ = nullptr;
  // As on one thread, the failure of the first term in slot order (the terms after it may have
  // run here, on the other thread).
  if (split_error_) std::rethrow_exception(split_error_);
}

void Simulator::updateSplit() {
  // Every kBalanceSteps steps (a window): the time the window that ended spent in step(), then the
  // mode of the next. One window in the other mode now and then (a probe; after kProbeWindows windows,
  // the interval doubling while the probes confirm the mode, up to 8 x) decides whether the
  // split pays: it is switched when the probe's window took less than kSwitchRatio x the last
  // window in the current mode. A loaded machine makes the split slower than one thread (the
  // helper waits for a core); an idle one, faster (docs/PERFORMANCE.md).
  constexpr int kProbeWindows = 8;
  constexpr double kSwitchRatio = 0.97;
  if (split_steps_++ % kBalanceSteps != 0) return;
  if (split_steps_ > 1) {
    const double elapsed = window_busy_s_;
    if (probing_) {
      probing_ = false;
      if (elapsed < kSwitchRatio * last_window_s_) {
        split_on_ = !split_on_;
        probe_interval_ = kProbeWindows;
        ++split_switches_;
      } else {
        probe_interval_ = std::min(8 * kProbeWindows, 2 * probe_interval_);
      }
    } else {
      last_window_s_ = elapsed;
      if (++windows_since_probe_ >= probe_interval_) {
        probing_ = true;
        windows_since_probe_ = 0;
      }
    }
  }
  window_busy_s_ = 0.0;
  split_active_ = probing_ ? !split_on_ : split_on_;
  if (split_active_) balanceTerms();
}

void Simulator::runSlot(std::size_t s, bool prepare, StepContext& ctx) {
  try {
    if (prepare) {
      prepareSlot(slots_[s], ctx);
    } else {
      computeSlot(slots_[s], ctx);
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(split_error_mutex_);
    if (s < split_error_slot_) split_error_slot_ = s, split_error_ = std::current_exception();
  }
}

void Simulator::prepareSlot(Slot& slot, StepContext& ctx) {
  const auto start = Clock::now();
  slot.term->prepare(ctx);
  const double seconds = secondsSince(start);
  slot.profile.seconds += seconds;
  slot.window_seconds += seconds;
}

void Simulator::computeSlot(Slot& slot, StepContext& ctx) {
  const auto start = Clock::now();
  slot.force.setZero();
  slot.energy = slot.term->compute(ctx, slot.force);
  const double seconds = secondsSince(start);
  slot.profile.seconds += seconds;
  slot.window_seconds += seconds;
  ++slot.profile.calls;
}

void Simulator::balanceTerms() {
  // The groups and whether they may move are addSlot()'s; the scratch vectors are sized there.
  const std::size_t num_slots = slots_.size();
  const std::vector<int>& group = balance_group_;
  const std::vector<char>& movable = balance_movable_;
  std::vector<double>& load = balance_load_;
  std::vector<int>& order = balance_order_;
  std::fill(load.begin(), load.end(), 0.0);
  order.clear();
  // Each group's prepare() + compute() time since the last assignment. Before any measurement
  // (the first assignment): the contact terms, the costliest group on both shipped scenarios,
  // count 1 and the others a little.
  bool measured = false;
  for (std::size_t s = 0; s < num_slots; ++s) measured = measured || slots_[s].window_seconds > 0.0;
  for (std::size_t s = 0; s < num_slots; ++s) {
    const std::size_t g = static_cast<std::size_t>(group[s]);
    load[g] += measured ? slots_[s].window_seconds : (isContact(slots_[s].term->name()) ? 1.0 : 0.5 / static_cast<double>(num_slots));
    slots_[s].window_seconds = 0.0;
  }
  double caller = 0.0, worker = 0.0;
  for (std::size_t g = 0; g < num_slots; ++g) {
    if (group[g] != static_cast<int>(g)) continue;
    if (movable[g]) {
      order.push_back(static_cast<int>(g));
    } else {
      caller += load[g];
    }
  }
  // The movable groups longest first, each to the less loaded thread (the caller on a tie).
  for (std::size_t i = 1; i < order.size(); ++i) {  // insertion sort: stable, no buffer (std::stable_sort allocates)
    const int g = order[i];
    std::size_t j = i;
    for (; j > 0 && load[static_cast<std::size_t>(order[j - 1])] < load[static_cast<std::size_t>(g)]; --j) order[j] = order[j - 1];
    order[j] = g;
  }
  for (std::size_t s = 0; s < num_slots; ++s) slots_[s].on_worker = false;
  worker_groups_.clear();
  for (int g : order) {
    const bool to_worker = worker < caller;
    (to_worker ? worker : caller) += load[static_cast<std::size_t>(g)];
    if (!to_worker) continue;
    worker_groups_.push_back(g);  // the helper's jobs, longest first
    for (std::size_t s = 0; s < num_slots; ++s) {
      if (group[s] == g) slots_[s].on_worker = true;
    }
  }
}

std::string Simulator::nonFiniteTermReason(double t) const {
  std::ostringstream why;
  why.precision(9);
  for (const Slot& slot : slots_) {
    for (int i = 0; i < slot.force.cols(); ++i) {
      if (!slot.force.col(i).allFinite()) {
        why << "term '" << slot.term->name() << "' produced a non-finite force at node " << i << " at t = " << t << " s";
        return why.str();
      }
    }
    if (!std::isfinite(slot.energy)) {
      why << "term '" << slot.term->name() << "' returned a non-finite energy at t = " << t << " s";
      return why.str();
    }
  }
  return "";
}

void Simulator::finishTerms(State& state, double t, double dt) {
  // Finish (volumes for the next gas step)
  StepContext after{*model_, state, t, dt};
  for (Slot& slot : slots_) {
    const auto start = Clock::now();
    slot.term->finish(after);
    slot.profile.seconds += secondsSince(start);
  }
}

}  // namespace core
}  // namespace inflatable_deployment
