#pragma once
// Scratch folders for the test_workloads suites: named by tag and pid, removed when the suite ends.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace spikenerf::testing {

inline std::vector<std::string>& made_dirs() {
  static std::vector<std::string> m;
  return m;
}

struct TempDirCleanup : ::testing::Environment {
  void TearDown() override {
    for (const auto& d : made_dirs()) std::filesystem::remove_all(d);
  }
};
inline ::testing::Environment* const temp_dir_cleanup = ::testing::AddGlobalTestEnvironment(new TempDirCleanup);

// <tmp>/<prefix>_<tag>_<pid>, emptied; created only when `create` (some tests need it absent).
inline std::string temp_dir(const std::string& prefix, const std::string& tag, bool create) {
  const auto p = std::filesystem::temp_directory_path() / fmt::format("{}_{}_{}", prefix, tag, ::getpid());
  std::filesystem::remove_all(p);
  if (create) std::filesystem::create_directories(p);
  made_dirs().push_back(p.string());
  return p.string();
}

}  // namespace spikenerf::testing
