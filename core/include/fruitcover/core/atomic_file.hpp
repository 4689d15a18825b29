#pragma once
/// @file
/// Writing result files so that a crash or a kill never leaves a half-written file behind.

#include <filesystem>
#include <string_view>

namespace fruitcover {

/// Writes `bytes` to `path` atomically: into a temporary file in the same folder, flushed, then
/// renamed over `path`. Creates the parent folder. Throws InputError naming the path on failure;
/// an existing file at `path` is left untouched when writing fails, and a path that names a
/// folder, device, FIFO or socket is refused before anything is written.
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);

/// Throws InputError naming `path` when a file could not be written there (its folder cannot be
/// made or written, or it names a folder, a device, a FIFO or a socket): checked before long
/// work, not after it.
void requireWritableFile(const std::filesystem::path& path);

/// A folder of results written in full or not at all. Files go into a fresh staging folder beside
/// the target (`.NAME.staging-PID`); `commit` moves it into place, replacing what was there, so a
/// reader never sees old and new files mixed and a kill leaves the old folder as it was. Made
/// before the work, it also checks that the target can be written, so that a bad --out fails
/// first, not after minutes of work. Staging folders of processes that no longer run are removed,
/// except a killed commit's previous results, which are put back when the target is missing.
class StagedFolder {
 public:
  /// Throws InputError naming `target` when it is a file or its parent cannot be written.
  explicit StagedFolder(std::filesystem::path target);
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  /// Removes the staging folder unless committed.
  ~StagedFolder();

  /// Where to write.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Moves the staged files into place, replacing the target in one step (renameat2's
  /// RENAME_EXCHANGE; two renames where the file system lacks it); throws InputError naming the
  /// target on failure.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

/// Reads a whole file; throws InputError naming the path and the real cause (see
/// requireReadableFile) if it cannot be read.
std::string readFile(const std::filesystem::path& path);

/// Throws InputError "PATH: <what> not found" / "is a folder, expected a <what>" / "cannot read:
/// Permission denied" when `path` cannot be read as a regular file; `what` names the kind of file
/// expected ("map file", "SDF file").
void requireReadableFile(const std::filesystem::path& path, std::string_view what = "file");

}  // namespace fruitcover
