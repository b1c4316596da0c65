// Scratch files and folders of the running test process: under the system's temporary
// folder, with the process id in the name, so that two suites at once (two builds', or a
// local run beside CI) do not share or remove each other's files.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace dem::test {

/// TMP/NAME_PID.
inline std::filesystem::path scratch_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

/// The scratch path of the running GoogleTest test: TMP/PREFIX_TESTNAME_PID.
inline std::filesystem::path scratch_path_of_test(const std::string& prefix) {
  return scratch_path(prefix + "_" +
                      ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

}  // namespace dem::test
