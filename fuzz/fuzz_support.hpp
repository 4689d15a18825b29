#pragma once
// What every fuzz target shares: a scratch folder per process for parsers that read files, and
// the rule that bad input may only end as InputError (the CLI's exit 2). Any other exception, a
// crash, a sanitizer report or a hang is a finding.

#include "fruitcover/core/error.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace fruitcover::fuzz {

/// A folder of this process's own under the temporary folder, made once.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() / ("fruitcover-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `bytes` to `name` in the scratch folder and returns its path.
inline std::filesystem::path writeScratch(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = scratch() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

/// Runs `parse` on one input: InputError is the expected answer to bad input; anything else aborts
/// so that libFuzzer records the input.
template <class Parse>
int run(const std::uint8_t* data, std::size_t size, Parse&& parse) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    parse(bytes);
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz finding: an exception other than InputError: %s\n", e.what());
    std::abort();
  }
  return 0;
}

}  // namespace fruitcover::fuzz
