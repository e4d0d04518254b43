#ifndef ROOMCAT_TESTS_FUZZ_FUZZ_TEMP_FILE_H_
#define ROOMCAT_TESTS_FUZZ_FUZZ_TEMP_FILE_H_

// The readers under test take a path (they stream files), so each fuzz input
// is written to one per-process file that is rewritten for every input.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace roomcat::fuzz {

inline const std::filesystem::path& FuzzInputPath(const char* suffix) {
  static const std::filesystem::path* const path = [suffix] {
    const char* dir = std::getenv("TMPDIR");
    auto* p = new std::filesystem::path(std::filesystem::path(dir && *dir ? dir : "/tmp") /
                                        ("roomcat-fuzz-" + std::to_string(getpid()) + suffix));
    return p;
  }();
  return *path;
}

inline const std::filesystem::path& WriteFuzzInput(const uint8_t* data, size_t size,
                                                   const char* suffix) {
  const std::filesystem::path& path = FuzzInputPath(suffix);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace roomcat::fuzz

#endif  // ROOMCAT_TESTS_FUZZ_FUZZ_TEMP_FILE_H_
