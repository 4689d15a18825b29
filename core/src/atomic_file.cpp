#include "fruitcover/core/atomic_file.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <fcntl.h>
#include <cstdio>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc 2.28+)
#include <cstring>
#include <fstream>
#include <sstream>
#include <csignal>
#include <cstdlib>
#include <unistd.h>

namespace fruitcover {

namespace {

// The cause of the last failed call, never "Success": a short write with errno 0 is a full disk.
std::string lastError() { return errno != 0 ? std::strerror(errno) : "short write (is the disk full?)"; }

// An output path that names a device, FIFO or socket would be replaced by a regular file (as root,
// /dev/null itself): refused. A symbolic link counts as what it points to.
void requireReplaceable(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) {
    throw InputError(fmt::format("{}: is a folder, expected a file name to write", path.string()));
  }
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    const char* kind = fs::is_character_file(status) || fs::is_block_file(status) ? "a device"
                       : fs::is_fifo(status)                                     ? "a FIFO"
                       : fs::is_socket(status)                                   ? "a socket"
                                                                                 : "not a regular file";
    throw InputError(fmt::format("{}: exists and is {}, not a regular file; writing would replace it (give another "
                                 "output)",
                                 path.string(), kind));
  }
}

}  // namespace

void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  namespace fs = std::filesystem;
  requireReplaceable(path);
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec) {
      throw InputError(fmt::format("{}: cannot create folder: {}", path.parent_path().string(), ec.message()));
    }
  }
  const fs::path tmp = path.parent_path() / fmt::format(".{}.tmp{}", path.filename().string(), ::getpid());
  errno = 0;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw InputError(fmt::format("{}: cannot write: {}", path.string(), lastError()));
  }
  std::size_t written = 0;
  std::string failure;
  while (written < bytes.size() && failure.empty()) {
    errno = 0;
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      failure = lastError();
    }
  }
  if (failure.empty()) {
    errno = 0;
    if (::fsync(fd) != 0) failure = lastError();
  }
  errno = 0;
  if (::close(fd) != 0 && failure.empty()) failure = lastError();
  if (!failure.empty()) {
    fs::remove(tmp, ec);
    throw InputError(fmt::format("{}: write failed: {}", path.string(), failure));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(fmt::format("{}: cannot replace file: {}", path.string(), ec.message()));
  }
}

void requireReadableFile(const std::filesystem::path& path, std::string_view what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) {
    throw InputError(fmt::format("{}: {} not found", path.string(), what));
  }
  if (fs::is_directory(status)) {
    throw InputError(fmt::format("{}: is a folder, expected a {}", path.string(), what));
  }
  if (!fs::is_regular_file(status)) {
    throw InputError(fmt::format("{}: not a regular file, expected a {}", path.string(), what));
  }
  if (::access(path.c_str(), R_OK) != 0) {
    throw InputError(fmt::format("{}: cannot read: {}", path.string(), std::strerror(errno)));
  }
}

namespace {

// A staging folder's owner, from its name ".NAME.staging-PID"; 0 when it is not one.
pid_t stagingOwner(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0) return 0;
  char* end = nullptr;
  const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
  return (*end == '\0' || std::string_view(end) == ".old") && pid > 0 ? static_cast<pid_t>(pid) : 0;
}

}  // namespace

StagedFolder::StagedFolder(std::filesystem::path target) : target_(std::move(target)) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (target_.filename().empty()) target_ = target_.parent_path();
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec)) {
    throw InputError(fmt::format("{}: exists and is not a folder; give another output folder", target_.string()));
  }
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) {
    throw InputError(fmt::format("{}: cannot create the output folder: {}", target_.string(), ec.message()));
  }
  const std::string prefix = "." + target_.filename().string() + ".staging-";
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    const pid_t owner = stagingOwner(name, prefix);
    if (owner == 0 || owner == ::getpid() || ::kill(owner, 0) == 0 || errno != ESRCH) continue;
    // Left by a process that was killed. Its `.old` folder is the previous results when the kill
    // came between the two renames of a commit without RENAME_EXCHANGE: put back, not removed.
    std::error_code missing;
    if (name.ends_with(".old") && !fs::exists(target_, missing)) {
      fs::rename(entry.path(), target_, ec);
      if (!ec) continue;
    }
    fs::remove_all(entry.path(), ec);
  }
  staging_ = parent / (prefix + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) {
    throw InputError(fmt::format("{}: cannot write the output folder: {}", target_.string(), ec.message()));
  }
}

StagedFolder::~StagedFolder() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
  }
}

void StagedFolder::commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    // One step: the new folder takes the target's place and the old one the staging name, so a
    // reader or a kill never finds no folder at the target.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      fs::remove_all(staging_, ec);  // the old results
      return;
    }
    if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP) {
      throw InputError(fmt::format("{}: cannot replace the old folder: {}", target_.string(), std::strerror(errno)));
    }
    // A file system without the exchange (some network and FUSE ones): two renames, whose gap the
    // next StagedFolder of this target closes by putting the `.old` folder back.
  }
  const fs::path old = staging_.string() + ".old";
  fs::remove_all(old, ec);
  if (fs::exists(target_, ec)) {
    fs::rename(target_, old, ec);
    if (ec) throw InputError(fmt::format("{}: cannot replace the old folder: {}", target_.string(), ec.message()));
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    std::error_code restore;
    fs::rename(old, target_, restore);
    throw InputError(fmt::format("{}: cannot move the results into place: {}", target_.string(), ec.message()));
  }
  committed_ = true;
  fs::remove_all(old, ec);
}

void requireWritableFile(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  requireReplaceable(path);
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(fmt::format("{}: cannot create folder: {}", parent.string(), ec.message()));
  const fs::path probe = parent / fmt::format(".{}.probe{}", path.filename().string(), ::getpid());
  errno = 0;
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(fmt::format("{}: cannot write: {}", path.string(), lastError()));
  ::close(fd);
  fs::remove(probe, ec);
}

std::string readFile(const std::filesystem::path& path) {
  requireReadableFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot open: {}", path.string(), std::strerror(errno)));
  }
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) {
    throw InputError(fmt::format("{}: read failed", path.string()));
  }
  return std::move(out).str();
}

}  // namespace fruitcover
