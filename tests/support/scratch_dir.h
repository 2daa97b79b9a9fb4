#pragma once
// A per-test scratch folder: <tmp>/facefarm_<area>_<test name>_<pid>, emptied and created
// fresh, so tests of one area can run in parallel processes without meeting each other's
// files. Shared by every test fixture that writes files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace facefarm::test {

inline std::filesystem::path fresh_scratch_dir(const std::string& area) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("facefarm_" + area + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
       std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace facefarm::test
