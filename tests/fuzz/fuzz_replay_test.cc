// Replays every checked-in input of one fuzz target (tests/fuzz/corpus/<target>,
// seeds and former crashes) through the target's entry point, in the normal
// test build (no libFuzzer needed). A crash, sanitizer report or abort in the
// target fails this test; under deploy/sanitize.sh it runs with ASan/UBSan.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace {

TEST(FuzzReplayTest, EveryCheckedInInputRunsCleanly) {
  const std::filesystem::path dir = ROOMCAT_FUZZ_CORPUS;
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(dir)) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
  }
  if (files.empty()) GTEST_SKIP() << "no checked-in inputs in " << dir;
  std::sort(files.begin(), files.end());
  if (LLVMFuzzerInitialize != nullptr) {
    int argc = 0;
    char** argv = nullptr;
    LLVMFuzzerInitialize(&argc, &argv);
  }
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()),
              0);
  }
  std::cout << "replayed " << files.size() << " inputs from " << dir << "\n";
}

}  // namespace
