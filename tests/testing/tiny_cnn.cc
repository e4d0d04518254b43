#include "tests/testing/tiny_cnn.h"

#include <cstdint>
#include <fstream>

namespace roomcat::testing {
namespace {

constexpr char kCfg[] = R"([net]
width=4
height=4
channels=3

[convolutional]
filters=2
size=1
stride=1
pad=0
activation=linear

[convolutional]
filters=1
size=1
stride=1
pad=0
activation=linear
)";

void WriteWeights(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  // OpenCV 4.6's reader: int32 major, minor, revision; then `seen` as a
  // uint64 when major * 10 + minor >= 2 (else int32); then per
  // convolutional layer biases, [batch-norm scales, means, variances],
  // weights (filters x channels x size x size).
  const int32_t header[3] = {0, 2, 0};
  const uint64_t seen = 0;
  out.write(reinterpret_cast<const char*>(header), sizeof(header));
  out.write(reinterpret_cast<const char*>(&seen), sizeof(seen));
  const float layer0[] = {0.1f, -0.2f, 1.0f, 2.0f, 3.0f, -1.0f, 0.5f, 0.25f};
  const float layer1[] = {0.3f, 0.5f, -2.0f};
  out.write(reinterpret_cast<const char*>(layer0), sizeof(layer0));
  out.write(reinterpret_cast<const char*>(layer1), sizeof(layer1));
}

}  // namespace

TinyCnnFiles WriteTinyCnn(const std::filesystem::path& dir) {
  TinyCnnFiles files{dir / "tiny.weights", dir / "tiny.cfg"};
  std::ofstream(files.config) << kCfg;
  WriteWeights(files.weights);
  return files;
}

}  // namespace roomcat::testing
