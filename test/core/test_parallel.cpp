// parallel.hpp: loops fork an OpenMP team only when the work is worth it and more than one
// thread is allowed, and give the same results either way.
#include <gtest/gtest.h>

#include <omp.h>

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

}  // namespace
