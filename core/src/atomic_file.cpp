#include "fruitcover/core/atomic_file.hpp"

#include "fruitcover/core/error.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <fcntl.h>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace fruitcover {

namespace {

// The cause of the last failed call, never "Success": a short write with errno 0 is a full disk.
std::string lastError() { return errno != 0 ? std::strerror(errno) : "short write (is the disk full?)"; }

}  // namespace

void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  namespace fs = std::filesystem;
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
