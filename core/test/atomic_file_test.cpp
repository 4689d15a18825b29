#include "fruitcover/testsupport/scratch_dir.hpp"
#include "fruitcover/core/atomic_file.hpp"

#include "fruitcover/core/error.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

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

// Issue 35, item 3: an output path naming a device, FIFO or socket was replaced by a regular file
// (as root, /dev/null itself). Refused before anything is written, and the node stays.
TEST(AtomicFile, DevicesFifosAndSocketsAreNotReplaced) {
  const fs::path dir = ::fruitcover::testing::scratchDir("atomic_special");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const fs::path socket_path = dir / "socket";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof(address.sun_path), "%s", socket_path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  std::vector<std::pair<fs::path, std::string>> nodes{{fifo, "a FIFO"}, {socket_path, "a socket"}};
  // A character device as `mknod n c 1 7` makes one (needs root, as in CI; /dev/null otherwise).
  const fs::path device = dir / "device";
  nodes.emplace_back(::mknod(device.c_str(), S_IFCHR | 0644, makedev(1, 7)) == 0 ? device : fs::path("/dev/null"), "a device");
  for (const auto& [node, kind] : nodes) {
    for (const bool check_only : {true, false}) {
      try {
        if (check_only) {
          requireWritableFile(node);
        } else {
          writeFileAtomic(node, "data");
        }
        ADD_FAILURE() << node << " was taken as an output";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("exists and is " + kind), std::string::npos) << e.what();
      }
      EXPECT_FALSE(fs::is_regular_file(node)) << node;
    }
  }
  ::close(fd);
  fs::remove_all(dir);
}

// A process id that no longer runs: a child that has exited and been reaped.
pid_t deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

// Issue 35, item 6: replacing a folder left a window (target renamed away, staging not yet in
// place) in which a kill left nothing at the target. The commit exchanges the two in one step; a
// kill inside the old two-rename gap is repaired by the next run, which puts the `.old` back.
TEST(StagedFolder, ReplacingIsOneStepAndAKilledCommitIsRepaired) {
  const fs::path dir = ::fruitcover::testing::scratchDir("staged_exchange");
  fs::remove_all(dir);
  const fs::path target = dir / "trial";
  {
    StagedFolder first(target);
    writeFileAtomic(first.path() / "metrics.csv", "old");
    first.commit();
  }
  {
    StagedFolder second(target);
    writeFileAtomic(second.path() / "metrics.csv", "new");
    second.commit();
  }
  EXPECT_EQ(readFile(target / "metrics.csv"), "new");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1) << "the old folder and the staging folder are gone";
  // A run killed between the two renames of a commit: no target, the previous results in `.old`.
  const fs::path old = dir / (".trial.staging-" + std::to_string(deadPid()) + ".old");
  fs::rename(target, old);
  {
    StagedFolder again(target);  // the next run, before its work
    EXPECT_EQ(readFile(target / "metrics.csv"), "new") << "the previous results are back in place";
    EXPECT_FALSE(fs::exists(old));
  }
  EXPECT_EQ(readFile(target / "metrics.csv"), "new");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fruitcover
