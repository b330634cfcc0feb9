// Helpers for tests that touch files: a scratch directory and the data root.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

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

}  // namespace segstereo::testing

#define SEGSTEREO_REQUIRE_DATA(var, relative)                                   \
  const std::string var = ::segstereo::testing::DataFile(relative);            \
  if (var.empty()) GTEST_SKIP() << "data file absent: " << (relative)
