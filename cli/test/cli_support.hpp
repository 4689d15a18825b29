#pragma once
// Running the fruitcover executable from tests: exit status and output, the two streams together
// or apart, and a scratch folder per test.

#include "fruitcover/testsupport/scratch_dir.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>

namespace fruitcover::testing {

struct Result {
  int status = -1;
  std::string output;  ///< stdout and stderr together (or stdout alone from runSplit)
  std::string errors;  ///< stderr, from runSplit
};

inline int exitStatus(int raw) { return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw); }

inline std::string readAll(FILE* pipe) {
  std::string text;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) text += buffer.data();
  return text;
}

inline std::string fileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Runs `fruitcover ARGS` through the shell, both streams into `output`; `shell_prefix` (shell
/// commands ending in "; ") runs first, e.g. to limit the file size the program may write.
inline Result run(const std::string& args, const std::string& shell_prefix = "") {
  const std::string command = shell_prefix + std::string(FRUITCOVER_EXE) + " " + args + " 2>&1";
  Result result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  result.output = readAll(pipe);
  result.status = exitStatus(pclose(pipe));
  return result;
}

/// Runs `fruitcover ARGS` with stdout into `output` and stderr into `errors` (through `stderr_file`).
inline Result runSplit(const std::string& args, const std::filesystem::path& stderr_file) {
  const std::string command = std::string(FRUITCOVER_EXE) + " " + args + " 2>'" + stderr_file.string() + "'";
  Result result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  result.output = readAll(pipe);
  result.status = exitStatus(pclose(pipe));
  result.errors = fileBytes(stderr_file);
  return result;
}

inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

/// A scratch folder per test, removed afterwards.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratchDir("cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

}  // namespace fruitcover::testing
