// parallel.hpp: loops fork an OpenMP team only when the work is worth it and more than one
// thread is allowed, and give the same results either way.
#include <gtest/gtest.h>

#include <omp.h>

#include <chrono>
#include <cstdio>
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
  int in_team = 0;
  parallelRegion(true, [&] {
#pragma omp atomic
    in_team += omp_in_parallel() ? 1 : 0;
  });
  EXPECT_EQ(in_team, 2);
}


// Every job of a call runs once, on the helper or on the caller (whichever claims it first),
// with InlineOnly; the spin-then-sleep hand-off holds over many calls, with pauses longer than
// the spin between some (the condition-variable path).
TEST(Parallel, HelperAndCallerShareTheJobs) {
  HelperThread helper;
  struct Jobs {
    std::vector<int> runs = std::vector<int>(16, 0);
    std::vector<std::thread::id> ids = std::vector<std::thread::id>(16);
    bool all_inline = true;
    static void run(void* p, int i) {
      Jobs& jobs = *static_cast<Jobs*>(p);
      ++jobs.runs[static_cast<size_t>(i)];
      jobs.ids[static_cast<size_t>(i)] = std::this_thread::get_id();
      jobs.all_inline = jobs.all_inline && t_inline_only;
      volatile double x = 0.0;  // a few microseconds of work each
      for (int k = 0; k < 2000; ++k) x = x + 1e-3 * k;
    }
  } jobs;
  int helper_ran = 0;
  for (int call = 0; call < 500; ++call) {
    bool mine_inline = false;
    helper.runBeside(&Jobs::run, &jobs, 16, [&] { mine_inline = t_inline_only; });
    for (int i = 0; i < 16; ++i) ASSERT_EQ(jobs.runs[static_cast<size_t>(i)], call + 1) << "job " << i;
    for (const std::thread::id& id : jobs.ids) helper_ran += id != std::this_thread::get_id() ? 1 : 0;
    EXPECT_TRUE(mine_inline);
    if (call % 100 == 0) std::this_thread::sleep_for(std::chrono::duration<double>(3 * HelperThread::kSpinSeconds));
  }
  EXPECT_TRUE(jobs.all_inline);
  EXPECT_FALSE(t_inline_only);  // restored on the caller
  std::printf("the helper ran %d of %d jobs\n", helper_ran, 500 * 16);
  EXPECT_GT(helper_ran, 0);  // over 8,000 jobs of microseconds, some certainly (the thread runs)
  // Asleep (no job for longer than its spin), the helper wakes for the next calls: within 2 s of
  // calls it takes a job (a lost wake-up would leave every job to the caller).
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_for(std::chrono::duration<double>(5 * HelperThread::kSpinSeconds));
    bool woke = false;
    const auto start = std::chrono::steady_clock::now();
    while (!woke && std::chrono::steady_clock::now() - start < std::chrono::seconds(2)) {
      helper.runBeside(&Jobs::run, &jobs, 16, [] {});
      for (const std::thread::id& id : jobs.ids) woke = woke || id != std::this_thread::get_id();
    }
    EXPECT_TRUE(woke) << "round " << round;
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
