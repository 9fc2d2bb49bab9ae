#pragma once
/// @file parallel.hpp
/// OpenMP regions entered only when they can pay.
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

#include <omp.h>

namespace inflatable_deployment {
namespace core {

/// True when a region over work that is `worth` threads should fork a team.
inline bool forkThreads(bool worth) { return worth && omp_get_max_threads() > 1; }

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
