// parallel.hpp: loops fork an OpenMP team only when the work is worth it and more than one
// thread is allowed, and give the same results either way.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/parallel.hpp"

using namespace inflatable_deployment::core;

namespace {

/// Restores the thread count a test changes.
struct ThreadCount {
  int saved = omp_get_max_threads();
  ~ThreadCount() { omp_set_num_threads(saved); }
};

// One thread: no team is forked (omp_in_parallel() stays false in every body), so no region
// pays libgomp's futex wake; an orphaned `omp for` in a region body runs every iteration here.
TEST(Parallel, OneThreadRunsInline) {
  ThreadCount restore;
  omp_set_num_threads(1);
  int forked = 0;
  parallelFor(1000, true, [&](int) { forked += omp_in_parallel() ? 1 : 0; });
  EXPECT_EQ(parallelCount(1000, true, [&](int) { return omp_in_parallel() ? 1 : 0; }), 0);
  std::vector<int> seen(1000, 0);
  parallelRegion(true, [&] {
    forked += omp_in_parallel() ? 1 : 0;
    EXPECT_EQ(omp_get_thread_num(), 0);
#pragma omp for schedule(static)
    for (int i = 0; i < 1000; ++i) ++seen[static_cast<size_t>(i)];
  });
  EXPECT_EQ(forked, 0);
  for (int v : seen) EXPECT_EQ(v, 1);
}

// Work not worth threads runs inline whatever the thread count.
TEST(Parallel, SmallWorkRunsInline) {
  ThreadCount restore;
  omp_set_num_threads(2);
  EXPECT_FALSE(forkThreads(false));
  EXPECT_EQ(parallelCount(100, false, [&](int) { return omp_in_parallel() ? 1 : 0; }), 0);
}

// Two threads: a team is forked, every iteration runs once, and the count is the serial one.
TEST(Parallel, TwoThreadsSameResults) {
  ThreadCount restore;
  omp_set_num_threads(2);
  ASSERT_TRUE(forkThreads(true));
  std::vector<double> a(10000, 0.0), b(10000, 0.0);
  parallelFor(10000, true, [&](int i) { a[static_cast<size_t>(i)] = 0.5 * i; });
  for (int i = 0; i < 10000; ++i) b[static_cast<size_t>(i)] = 0.5 * i;
  EXPECT_EQ(a, b);
  const auto odd = [](int i) { return i % 2; };
  EXPECT_EQ(parallelCount(10001, true, odd), 5000);
  EXPECT_EQ(parallelCount(10001, false, odd), 5000);
  // A team is forked: every member is in a parallel region and they number the team's size
  // (not asserted to be 2: OMP_DYNAMIC or a thread limit may shrink it).
  int members = 0, in_parallel = 0, team = 0;
  parallelRegion(true, [&] {
#pragma omp atomic
    ++members;
#pragma omp atomic
    in_parallel += omp_in_parallel() ? 1 : 0;
#pragma omp single
    team = omp_get_num_threads();
  });
  EXPECT_EQ(members, team);
  EXPECT_EQ(in_parallel, team > 1 ? team : 0);
}


// Every job of a call runs exactly once, whichever thread claims it, with InlineOnly; the
// hand-off holds over many calls, with pauses longer than the helper's spin between some (so the
// condition-variable path is taken too). Which thread ran a job is not asserted: it depends on
// the scheduler.
TEST(Parallel, EveryJobRunsOnceOverManyCalls) {
  HelperThread helper;
  struct Jobs {
    std::vector<std::atomic<int>> runs = std::vector<std::atomic<int>>(16);
    std::atomic<bool> all_inline{true};
    static void run(void* p, int i) {
      Jobs& jobs = *static_cast<Jobs*>(p);
      jobs.runs[static_cast<size_t>(i)].fetch_add(1);
      if (!t_inline_only) jobs.all_inline.store(false);
      volatile double x = 0.0;  // a few microseconds of work each, so both threads may claim
      for (int k = 0; k < 2000; ++k) x = x + 1e-3 * k;
    }
  } jobs;
  for (int call = 0; call < 500; ++call) {
    bool mine_inline = false;
    helper.runBeside(&Jobs::run, &jobs, 16, [&] { mine_inline = t_inline_only; });
    for (int i = 0; i < 16; ++i) ASSERT_EQ(jobs.runs[static_cast<size_t>(i)].load(), call + 1) << "job " << i << ", call " << call;
    EXPECT_TRUE(mine_inline);
    if (call % 100 == 0) std::this_thread::sleep_for(std::chrono::duration<double>(3 * HelperThread::kSpinSeconds));
  }
  EXPECT_TRUE(jobs.all_inline.load());
  EXPECT_FALSE(t_inline_only);  // restored on the caller
}

// The helper takes jobs, also after sleeping on its condition variable (no lost wake-up): two
// jobs that each wait for the other to have started can only both finish if two threads run them
// at the same time, i.e. the helper claimed one. The caller alone would wait in the first job
// until the timeout (a hang guard of 30 s, far above any scheduling delay; it fails the test).
TEST(Parallel, HelperTakesAJobAfterSleeping) {
  HelperThread helper;
  struct Rendezvous {
    std::atomic<int> arrived{0};
    std::atomic<int> met{0};
    static void run(void* p, int) {
      Rendezvous& r = *static_cast<Rendezvous*>(p);
      r.arrived.fetch_add(1);
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
      while (r.arrived.load() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
      if (r.arrived.load() >= 2) r.met.fetch_add(1);
    }
  };
  for (int round = 0; round < 3; ++round) {
    // Longer than the spin: the helper is (most likely) asleep on its condition variable; either
    // way the jobs must meet.
    std::this_thread::sleep_for(std::chrono::duration<double>(5 * HelperThread::kSpinSeconds));
    Rendezvous r;
    helper.runBeside(&Rendezvous::run, &r, 2, [] {});
    EXPECT_EQ(r.met.load(), 2) << "round " << round << ": the helper took no job";
  }
}

// Whatever the split between the caller's and the helper's part, work merged in part order is
// the serial work: a floating-point sum in iteration order, bit for bit, for every split point
// (the reference: the same sum by one plain loop).
TEST(Parallel, RangesMergedInPartOrderGiveTheSerialSumForEverySplit) {
  ThreadCount restore;
  omp_set_num_threads(1);
  HelperThread helper;
  const int n = 97;
  std::vector<double> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = 1.0 / (1.0 + i) * (i % 3 == 0 ? -1e8 : 1.0);  // order-sensitive
  double serial = 0.0;
  for (double x : v) serial += x;
  HelperScope scope(&helper);
  for (int split = 1; split < n; ++split) {
    std::vector<std::vector<double>> parts(2);
    parallelRanges(n, false, true, [&](int begin, int end, int part) {
      for (int i = begin; i < end; ++i) parts[static_cast<size_t>(part)].push_back(v[static_cast<size_t>(i)]);
    }, split);
    ASSERT_EQ(parts[0].size(), static_cast<size_t>(split));
    ASSERT_EQ(parts[1].size(), static_cast<size_t>(n - split));
    double merged = 0.0;
    for (const auto& part : parts)
      for (double x : part) merged += x;
    EXPECT_EQ(merged, serial) << "split " << split;
  }
}

// A helper that takes nothing (a descheduled one, for the caller): the caller runs every job
// itself and returns; nothing waits for the helper.
TEST(Parallel, CallerRunsTheJobsTheHelperDoesNotTake) {
  HelperThread idle(false);
  std::vector<std::thread::id> ids(8);
  auto record = [](void* p, int i) { (*static_cast<std::vector<std::thread::id>*>(p))[static_cast<size_t>(i)] = std::this_thread::get_id(); };
  for (int call = 0; call < 100; ++call) {
    idle.runBeside(record, &ids, 8, [] {});
    for (const std::thread::id& id : ids) ASSERT_EQ(id, std::this_thread::get_id());
  }
  // parallelRanges through it: both parts on the caller, in order.
  HelperScope scope(&idle);
  std::vector<int> order;
  parallelRanges(10, false, true, [&](int begin, int end, int part) {
    order.push_back(part);
    order.push_back(begin);
    order.push_back(end);
  });
  EXPECT_EQ(order, (std::vector<int>{0, 0, 5, 1, 5, 10}));
}

// An exception is rethrown after every job finished: the caller's own first, else the one of the
// lowest job index; the helper keeps working.
TEST(Parallel, HelperRethrowsAfterAllFinished) {
  for (bool claims : {true, false}) {
    HelperThread helper(claims);
    struct Jobs {
      std::vector<int> done = std::vector<int>(6, 0);
      static void run(void* p, int i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        static_cast<Jobs*>(p)->done[static_cast<size_t>(i)] = 1;
        if (i == 4) throw std::runtime_error("job 4 failed");
        if (i == 2) throw std::runtime_error("job 2 failed");
      }
    } jobs;
    try {
      helper.runBeside(&Jobs::run, &jobs, 6, [] {});
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "job 2 failed");
    }
    EXPECT_EQ(jobs.done, std::vector<int>(6, 1));  // every job ran before the rethrow
    std::fill(jobs.done.begin(), jobs.done.end(), 0);
    EXPECT_THROW(helper.runBeside(&Jobs::run, &jobs, 6, [] { throw std::logic_error("caller failed"); }), std::logic_error);
    EXPECT_EQ(jobs.done, std::vector<int>(6, 1));
    int value = 0;
    auto add = [](void* p, int) { ++*static_cast<int*>(p); };
    helper.runBeside(add, &value, 3, [] {});
    EXPECT_EQ(value, 3);
  }
}

// parallelRanges with a helper: two contiguous parts in order, every iteration once, the split
// where asked; one part without the helper, when not worth it, or on a thread that is InlineOnly.
TEST(Parallel, RangesShareWithTheHelperInOrder) {
  ThreadCount restore;
  omp_set_num_threads(1);
  HelperThread helper;
  auto parts_of = [](int n, bool worth, int split) {
    std::vector<std::pair<int, int>> parts(2, {-1, -1});
    std::vector<int> count(static_cast<size_t>(n), 0);
    parallelRanges(n, false, worth, [&](int begin, int end, int part) {
      parts[static_cast<size_t>(part)] = {begin, end};
      for (int i = begin; i < end; ++i) ++count[static_cast<size_t>(i)];
    }, split);
    for (int c : count) EXPECT_EQ(c, 1);
    return parts;
  };
  EXPECT_EQ(maxRangeParts(), 1);
  EXPECT_EQ(parts_of(101, true, -1)[1].first, -1);  // no helper in scope
  {
    HelperScope scope(&helper);
    EXPECT_EQ(maxRangeParts(), 2);
    auto parts = parts_of(101, true, -1);
    EXPECT_EQ(parts[0], std::make_pair(0, 51));
    EXPECT_EQ(parts[1], std::make_pair(51, 101));
    parts = parts_of(101, true, 90);
    EXPECT_EQ(parts[0], std::make_pair(0, 90));
    EXPECT_EQ(parts[1], std::make_pair(90, 101));
    parts = parts_of(101, false, -1);
    EXPECT_EQ(parts[0], std::make_pair(0, 101));
    EXPECT_EQ(parts[1].first, -1);
    {
      InlineOnly inline_only;
      EXPECT_EQ(maxRangeParts(), 1);
      EXPECT_EQ(parts_of(101, true, -1)[1].first, -1);
    }
  }
  EXPECT_EQ(maxRangeParts(), 1);
}

// InlineOnly keeps a thread's loops off OpenMP teams whatever the thread count.
TEST(Parallel, InlineOnlyForksNoTeam) {
  ThreadCount restore;
  omp_set_num_threads(2);
  ASSERT_TRUE(forkThreads(true));
  InlineOnly inline_only;
  EXPECT_FALSE(forkThreads(true));
  EXPECT_EQ(parallelCount(10000, true, [&](int) { return omp_in_parallel() ? 1 : 0; }), 0);
}

// The split of prefix sums at half their entries.
TEST(Parallel, SplitByEntries) {
  const int even[] = {0, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(splitByEntries(even, 6), 3);
  const int heavy_last[] = {0, 10, 10, 10, 100};
  EXPECT_EQ(splitByEntries(heavy_last, 4), 3);  // at most n - 1: the helper gets a node
  const int heavy_first[] = {0, 90, 95, 100};
  EXPECT_EQ(splitByEntries(heavy_first, 3), 1);
  const int none[] = {0, 0, 0, 0, 0};
  EXPECT_EQ(splitByEntries(none, 4), 2);  // the middle
  const int one[] = {0, 7};
  EXPECT_EQ(splitByEntries(one, 1), 1);
}

}  // namespace
