#pragma once
/// @file
/// Writing result files so that a crash or a kill never leaves a half-written file behind.

#include <filesystem>
#include <string_view>

namespace fruitcover {

/// Writes `bytes` to `path` atomically: into a temporary file in the same folder, flushed, then
/// renamed over `path`. Creates the parent folder. Throws InputError naming the path on failure;
/// an existing file at `path` is left untouched when writing fails.
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);

/// Reads a whole file; throws InputError naming the path and the real cause (see
/// requireReadableFile) if it cannot be read.
std::string readFile(const std::filesystem::path& path);

/// Throws InputError "PATH: <what> not found" / "is a folder, expected a <what>" / "cannot read:
/// Permission denied" when `path` cannot be read as a regular file; `what` names the kind of file
/// expected ("map file", "SDF file").
void requireReadableFile(const std::filesystem::path& path, std::string_view what = "file");

}  // namespace fruitcover
