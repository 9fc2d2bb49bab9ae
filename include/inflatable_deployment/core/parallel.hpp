#pragma once
/// @file parallel.hpp
/// Loops shared by threads only when it pays: OpenMP teams for large models, and one persistent
/// helper thread (HelperThread) for the models of a few thousand triangles.
///
/// libgomp ends every parallel region with a futex wake, a system call, even an `if (false)`
/// region run by one thread. Measured on this 2-core VM: 1.17 us per empty region of 64
/// iterations, against 0.013 us for the same loop without a region. The explicit step enters
/// about 20 regions, and the collision filter repeats its own.
///
/// So each loop forks only when the work is worth it and more than one thread is allowed
/// (omp_get_max_threads() > 1); otherwise it runs inline. A region body's orphaned `omp for`
/// then runs on this thread alone (omp_get_thread_num() is 0) and costs no system call.
/// The arithmetic is the same either way, and with one thread the iteration order is too.
///
/// The Simulator's term split (simulator.hpp) runs whole terms on a HelperThread beside the
/// caller, and lends it to the step's range loops (parallelRanges()) through HelperScope: one
/// hand-off of a few hundred nanoseconds instead of a region's fork and join.

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>

namespace inflatable_deployment {
namespace core {

/// Set on a thread that must run every loop itself: the two threads of the Simulator's term split
/// (HelperThread below), which each run whole terms side by side.
inline thread_local bool t_inline_only = false;

/// While alive, this thread's loops run inline (no OpenMP team is forked from it).
class InlineOnly {
 public:
  InlineOnly() : saved_(t_inline_only) { t_inline_only = true; }
  ~InlineOnly() { t_inline_only = saved_; }
  InlineOnly(const InlineOnly&) = delete;
  InlineOnly& operator=(const InlineOnly&) = delete;

 private:
  bool saved_;
};

/// One persistent thread that takes jobs beside the caller.
///
/// Why not an OpenMP region: the antenna's step is about 200 us; libgomp's passive waits (which
/// deploy_sim and the node set, for shared machines) wake a sleeping worker with a futex on every
/// region, and its active waits spin without bound. This thread spins for a bounded time after
/// each job (kSpinSeconds, longer than the serial rest of a step), then sleeps on a condition
/// variable: consecutive steps pay no system call, a run paused for longer than that costs no CPU.
///
/// The jobs of a call are claimed, one index at a time, by whichever thread gets to them first:
/// the helper from the moment they are posted, the caller once its own share is done. So a
/// helper that the scheduler has not run yet (a loaded machine) never holds the caller up: the
/// caller takes the jobs itself and waits only for one the helper has started. Which thread runs
/// a job decides nothing but the time: each job runs whole on one thread.
///
/// It runs with InlineOnly and one OpenMP thread: the loops of its jobs stay on it.
class HelperThread {
 public:
  /// Spin this long for the next job before sleeping [s].
  static constexpr double kSpinSeconds = 2e-3;
  /// A job: job(arg, index) for index in [0, count).
  using Job = void (*)(void* arg, int index);

  /// `claims` false: the helper never takes a job, the caller runs them all (tests).
  explicit HelperThread(bool claims = true) : claims_(claims), thread_([this] { loop(); }) {}
  ~HelperThread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true);
    }
    wake_.notify_one();
    thread_.join();
  }
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;

  /// Runs mine() on the caller and job(arg, i), i < count, on whichever thread claims i first
  /// (both with InlineOnly); returns when all are done. Exceptions: mine()'s, else the one of the
  /// lowest index that threw, is rethrown after all finished. No allocation unless one throws.
  template <typename Mine>
  void runBeside(Job job, void* arg, int count, Mine&& mine) {
    job_ = job;
    arg_ = arg;
    count_.store(count, std::memory_order_relaxed);
    failed_index_ = count;
    error_ = nullptr;
    completed_.store(0, std::memory_order_relaxed);
    const std::uint64_t ticket = ++ticket_;
    next_.store(ticket << kIndexBits, std::memory_order_release);  // publishes the fields above
    posted_.store(ticket);  // seq_cst: pairs with the helper's sleeping_
    if (sleeping_.load()) {
      std::lock_guard<std::mutex> lock(mutex_);
      wake_.notify_one();
    }
    std::exception_ptr own;
    {
      InlineOnly inline_only;
      try {
        mine();
      } catch (...) {
        own = std::current_exception();
      }
      runClaimed(ticket);  // what the helper has not taken yet
    }
    // The jobs the helper has started: spin, then yield, so that a helper descheduled on a
    // loaded machine gets the core.
    for (int spins = 0; completed_.load(std::memory_order_acquire) != count;) {
      if (spins < 4096) {
        ++spins;
        relax();
      } else {
        std::this_thread::yield();
      }
    }
    if (own) std::rethrow_exception(own);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  static constexpr int kIndexBits = 20;  ///< job indices per call < 2^20
  static void relax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }

  /// Claims and runs the jobs of `ticket` until none is left (or the call is over).
  void runClaimed(std::uint64_t ticket) {
    constexpr std::uint64_t kIndexMask = (std::uint64_t{1} << kIndexBits) - 1;
    std::uint64_t next = next_.load(std::memory_order_acquire);
    for (;;) {
      if ((next >> kIndexBits) != ticket) return;  // a later call (or an earlier one's leftover)
      const int index = static_cast<int>(next & kIndexMask);
      if (index >= count_.load(std::memory_order_relaxed)) return;  // (a later call's count fails the CAS below)
      if (!next_.compare_exchange_weak(next, next + 1, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
      try {
        job_(arg_, index);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex_);
        if (index < failed_index_) failed_index_ = index, error_ = std::current_exception();
      }
      completed_.fetch_add(1, std::memory_order_acq_rel);
      next = next_.load(std::memory_order_acquire);
    }
  }

  void loop() {
    InlineOnly inline_only;
    omp_set_num_threads(1);  // this thread's ICV: no team, and per-thread scratch sized for one
    std::uint64_t seen = 0;
    for (;;) {
      const auto start = std::chrono::steady_clock::now();
      for (int spins = 1; posted_.load() == seen && !stop_.load(); ++spins) {
        relax();
        if (spins % 256 != 0) continue;
        spins = 0;
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < kSpinSeconds) continue;
        std::unique_lock<std::mutex> lock(mutex_);
        sleeping_.store(true);  // seq_cst: the poster sees it, or this sees its ticket
        wake_.wait(lock, [&] { return posted_.load() != seen || stop_.load(); });
        sleeping_.store(false);
      }
      if (stop_.load()) return;
      seen = posted_.load();
      if (claims_) runClaimed(seen);
    }
  }

  const bool claims_;
  std::uint64_t ticket_ = 0;              ///< the caller's count of calls
  std::atomic<std::uint64_t> next_{0};    ///< ticket << kIndexBits | the next index to claim
  std::atomic<int> completed_{0};         ///< jobs of the current call finished
  std::atomic<std::uint64_t> posted_{0};  ///< the latest ticket, for the helper's wait
  std::atomic<bool> sleeping_{false};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::mutex error_mutex_;
  Job job_ = nullptr;
  void* arg_ = nullptr;
  std::atomic<int> count_{0};
  int failed_index_ = 0;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts after every member above is constructed
};

/// The helper this thread's range loops may use (set by HelperScope), or nullptr.
inline thread_local HelperThread* t_helper = nullptr;

/// While alive, this thread's parallelRanges() may share their work with `helper` (nullptr: none).
class HelperScope {
 public:
  explicit HelperScope(HelperThread* helper) : saved_(t_helper) { t_helper = helper; }
  ~HelperScope() { t_helper = saved_; }
  HelperScope(const HelperScope&) = delete;
  HelperScope& operator=(const HelperScope&) = delete;

 private:
  HelperThread* saved_;
};

/// True when a region over work that is `worth` threads should fork a team.
inline bool forkThreads(bool worth) { return worth && !t_inline_only && omp_get_max_threads() > 1; }

/// for (i = 0; i < n; ++i) body(i), statically scheduled over the team when forkThreads(worth).
template <typename Body>
void parallelFor(int n, bool worth, Body&& body) {
  if (forkThreads(worth)) {
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) body(i);
  } else {
    for (int i = 0; i < n; ++i) body(i);
  }
}

/// Sum over i < n of count(i), an integer (the same for any thread count); otherwise as parallelFor.
template <typename Count>
long long parallelCount(int n, bool worth, Count&& count) {
  long long total = 0;
  if (forkThreads(worth)) {
#pragma omp parallel for schedule(static) reduction(+ : total)
    for (int i = 0; i < n; ++i) total += count(i);
  } else {
    for (int i = 0; i < n; ++i) total += count(i);
  }
  return total;
}

/// The most parts parallelRanges() splits into on this thread (size per-part scratch with it).
inline int maxRangeParts() {
  const int team = omp_get_max_threads();
  return t_helper && !t_inline_only ? std::max(2, team) : std::max(1, team);
}

/// body(begin, end, part) over parts covering [0, n) in order, contiguous, parts numbered in
/// order (part < maxRangeParts()): two parts on this thread and its helper (HelperScope) when
/// `worth_helper`, else one part per thread of an OpenMP team when forkThreads(worth_team), else
/// one part. Work merged in part order is in iteration order, for any split. `helper_split`
/// (0 < it < n) is where the helper's part begins (to balance uneven iterations; default: the
/// middle).
template <typename Body>
void parallelRanges(int n, bool worth_team, bool worth_helper, Body&& body, int helper_split = -1) {
  if (n <= 0) return;
  if (t_helper && !t_inline_only && worth_helper && n > 1) {
    struct Part {
      std::remove_reference_t<Body>* body;
      int begin, end;
      static void run(void* p, int) {
        Part* part = static_cast<Part*>(p);
        (*part->body)(part->begin, part->end, 1);
      }
    };
    const int mid = helper_split > 0 && helper_split < n ? helper_split : n - n / 2;
    Part second{&body, mid, n};
    t_helper->runBeside(&Part::run, &second, 1, [&] { body(0, mid, 0); });
    return;
  }
  if (forkThreads(worth_team)) {
#pragma omp parallel
    {
      const int parts = omp_get_num_threads(), part = omp_get_thread_num();
      const int q = n / parts, r = n % parts;
      const int begin = part * q + std::min(part, r);
      body(begin, begin + q + (part < r ? 1 : 0), part);
    }
    return;
  }
  body(0, n, 0);
}

/// The i in [1, n - 1] where the prefix sums begin[0..n] (ascending, begin[0] = 0) first reach
/// half their total: a helper_split that gives both parts about the same number of entries
/// (the middle if there are none; n if n < 2).
template <typename Index>
int splitByEntries(const Index* begin, int n) {
  if (n < 2) return n;
  if (!(begin[n] > 0)) return n - n / 2;  // no entries: the middle
  // The smallest i in [1, n - 2] with begin[i] >= half, else n - 1.
  return static_cast<int>(std::lower_bound(begin + 1, begin + n - 1, begin[n] / 2) - begin);
}

/// region() run by a team when forkThreads(worth), else by this thread alone.
template <typename Region>
void parallelRegion(bool worth, Region&& region) {
  if (forkThreads(worth)) {
#pragma omp parallel
    region();
  } else {
    region();
  }
}

}  // namespace core
}  // namespace inflatable_deployment
