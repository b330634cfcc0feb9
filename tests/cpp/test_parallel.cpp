// The internal fork-join helpers: every item exactly once, exceptions reach
// the caller, a team survives many short steps and idle time.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "parallel.hpp"

namespace segstereo {
namespace {

TEST(Team, RunsEveryItemExactlyOnceOverManySteps) {
  for (int threads : {1, 2, 4}) {
    detail::Team team(threads);
    EXPECT_EQ(team.size(), threads);
    for (std::size_t n : {0u, 1u, 2u, 3u, 17u, 1000u}) {
      for (int step = 0; step < 200; ++step) {
        std::vector<std::atomic<int>> hits(n);
        std::atomic<int> bad_worker{0};
        team.Run(n, [&](std::size_t k, int worker) {
          hits[k].fetch_add(1);
          if (worker < 0 || worker >= threads) bad_worker.fetch_add(1);
        });
        for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(hits[k].load(), 1) << threads << " " << n << " " << k;
        ASSERT_EQ(bad_worker.load(), 0);
      }
    }
  }
}

TEST(Team, UsesTheOtherThreadsAndSurvivesIdleTime) {
  detail::Team team(2);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the worker goes to sleep
  std::atomic<int> by_other{0};
  for (int step = 0; step < 20; ++step)
    team.Run(64, [&](std::size_t, int worker) {
      if (worker == 1) by_other.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    });
  EXPECT_GT(by_other.load(), 0);
}

TEST(Team, AnExceptionReachesTheCallerAndTheTeamGoesOn) {
  detail::Team team(2);
  EXPECT_THROW(team.Run(100, [](std::size_t k, int) {
    if (k == 37) throw std::runtime_error("item 37");
  }),
               std::runtime_error);
  std::atomic<int> count{0};
  team.Run(10, [&](std::size_t, int) { count.fetch_add(1); });
  EXPECT_EQ(count.load(), 10);
}

TEST(ParallelFor, PiecesCoverTheRange) {
  for (int threads : {1, 2, 3}) {
    std::vector<int> hits(101, 0);
    detail::ParallelFor(threads, hits.size(), [&](std::size_t lo, std::size_t hi, std::size_t) {
      for (std::size_t k = lo; k < hi; ++k) ++hits[k];
    });
    for (int h : hits) EXPECT_EQ(h, 1);
  }
}

}  // namespace
}  // namespace segstereo
