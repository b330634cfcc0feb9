// The internal fork-join helpers: every item exactly once, exceptions reach
// the caller, a team survives many short steps and idle time, a thread that
// cannot start is an error (never std::terminate).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "parallel.hpp"
#include "test_support.hpp"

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

TEST(ParallelFor, NeverMoreThreadsThanItems) {
  std::mutex m;
  std::set<std::thread::id> ids;
  std::set<std::size_t> pieces;
  detail::ParallelFor(1000, 3, [&](std::size_t lo, std::size_t hi, std::size_t piece) {
    std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
    pieces.insert(piece);
    EXPECT_EQ(hi, lo + 1);
  });
  EXPECT_EQ(ids.size(), 3u);
  EXPECT_EQ(pieces, (std::set<std::size_t>{0, 1, 2}));
}

// Exit codes of the children below: 0 = std::system_error naming the thread
// after at least one thread had started (the case that used to end in
// std::terminate), 1 = no error, 2 = another message, 3 = another exception,
// 4 = not even the first thread started (the limit is too tight to test).
int ParallelForUnderALimit() {
  testing::LimitAddressSpaceForThreads(2);
  std::atomic<int> started{0};
  try {
    detail::ParallelFor(64, 64, [&](std::size_t, std::size_t, std::size_t piece) {
      if (piece > 0) started.fetch_add(1);
    });
  } catch (const std::system_error& e) {
    if (std::string(e.what()).find("could not start thread") == std::string::npos) return 2;
    return started.load() > 0 ? 0 : 4;  // read after ParallelFor joined the threads it started
  } catch (...) {
    return 3;
  }
  return 1;
}

int TeamUnderALimit() {
  return testing::ThreadStartFailure([] { detail::Team team(64); }, 64);
}

TEST(ThreadStart, AParallelForThatCannotStartItsThreadsThrows) {
  EXPECT_EXIT(std::_Exit(ParallelForUnderALimit()), ::testing::ExitedWithCode(0), "");
}

TEST(ThreadStart, ATeamThatCannotStartItsThreadsThrows) {
  EXPECT_EXIT(std::_Exit(TeamUnderALimit()), ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace segstereo
