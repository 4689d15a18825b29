#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/atomic_file.hpp"

#include "fruitcover/core/error.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace fruitcover {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReplaces) {
  const fs::path dir = ::fruitcover::testing::scratchDir("atomic_test");
  fs::remove_all(dir);
  const fs::path file = dir / "sub" / "out.txt";
  writeFileAtomic(file, "first");
  EXPECT_EQ(readFile(file), "first");
  writeFileAtomic(file, "second");
  EXPECT_EQ(readFile(file), "second");
  // No temporary file is left beside the result.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(file.parent_path())) {
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, FailureKeepsOldFileAndNamesPath) {
  const fs::path dir = ::fruitcover::testing::scratchDir("atomic_test2");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path blocker = dir / "blocker";
  writeFileAtomic(blocker, "keep");
  // A file where a folder is needed makes the write fail.
  try {
    writeFileAtomic(blocker / "x.txt", "data");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos);
  }
  EXPECT_EQ(readFile(blocker), "keep");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fruitcover
