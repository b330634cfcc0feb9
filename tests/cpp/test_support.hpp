// Helpers for tests that touch files: a scratch directory and the data root.
#pragma once

#include <gtest/gtest.h>

#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <initializer_list>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <system_error>
#include <vector>

namespace segstereo::testing {

// A fresh directory under the system temp dir, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name = std::string("segstereo_") + (info ? info->name() : "test") + "_" + std::to_string(rd());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// SEGSTEREO_DATA (ctest sets it), else ../shared/data next to the repository.
inline std::filesystem::path DataRoot() {
  if (const char* env = std::getenv("SEGSTEREO_DATA")) return env;
  return std::filesystem::path(__FILE__).parent_path() / ".." / ".." / ".." / "shared" / "data";
}

// The path of a data file, or an empty path when it is absent (callers GTEST_SKIP).
inline std::string DataFile(const std::string& relative) {
  const std::filesystem::path p = DataRoot() / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

// Lowers the address-space limit so that only about `stacks` more thread
// stacks fit (plus a few MiB): thread creation then fails the way it does
// under a container's or a shell's limits. Root is bound by it too. Only
// for a child process (EXPECT_EXIT), which never gets the room back.
inline void LimitAddressSpaceForThreads(int stacks) {
  pthread_attr_t attr;
  std::size_t stack = 8u << 20;
  if (pthread_getattr_default_np(&attr) == 0) {
    pthread_attr_getstacksize(&attr, &stack);
    pthread_attr_destroy(&attr);
  }
  unsigned long pages = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%lu", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  const rlim_t vm = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE));
  rlimit lim{};
  getrlimit(RLIMIT_AS, &lim);
  lim.rlim_cur = vm + static_cast<rlim_t>(stacks) * (stack + (64u << 10)) + (4u << 20);
  setrlimit(RLIMIT_AS, &lim);
}

// For a child process (EXPECT_EXIT): limits the address space to about two
// thread stacks (LimitAddressSpaceForThreads), runs `fn` (which asks for
// many threads) and returns its exit code: 0 = the thread helpers'
// std::system_error, "could not start thread i of n", for a thread after
// the second (at least one had started: the case that used to end in
// std::terminate), 1 = no error, 2 = another message (or n != count when
// count > 0), 3 = another exception, 4 = not even the first thread started
// (the limit is too tight to test).
template <class Fn>
int ThreadStartFailure(Fn&& fn, int count = 0) {
  LimitAddressSpaceForThreads(2);
  try {
    fn();
  } catch (const std::system_error& e) {
    int index = 0, n = 0;
    if (std::sscanf(e.what(), "could not start thread %d of %d", &index, &n) != 2 || (count > 0 && n != count))
      return 2;
    return index > 2 ? 0 : 4;  // thread 1 is the caller's
  } catch (...) {
    return 3;
  }
  return 1;
}

// The largest file this process may write, while it lives: a write past it
// fails with EFBIG (SIGXFSZ ignored), as on a full disk. Root is bound by it
// too. Restores the limit and the signal's handling.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    rlimit lim = old_;
    lim.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &lim);
    old_handler_ = signal(SIGXFSZ, SIG_IGN);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

// The names of the entries of a directory, sorted (temporary files left behind show up here).
inline std::vector<std::string> DirectoryEntries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Expects `fn` to throw E with a message containing every needle.
template <class E, class Fn>
void ExpectThrowWith(Fn&& fn, std::initializer_list<std::string> needles) {
  try {
    fn();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string msg = e.what();
    for (const std::string& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

}  // namespace segstereo::testing

#define SEGSTEREO_REQUIRE_DATA(var, relative)                                   \
  const std::string var = ::segstereo::testing::DataFile(relative);            \
  if (var.empty()) GTEST_SKIP() << "data file absent: " << (relative)
