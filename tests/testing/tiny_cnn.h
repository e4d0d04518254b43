#ifndef ROOMCAT_TESTS_TESTING_TINY_CNN_H_
#define ROOMCAT_TESTS_TESTING_TINY_CNN_H_

// A two-layer Darknet network of 1x1 linear convolutions, written by the
// test, so every output can be computed by hand (and any input size works):
//   conv_0: 3 -> 2 channels, W1 = [[1, 2, 3], [-1, 0.5, 0.25]], b1 = [0.1, -0.2]
//   conv_1: 2 -> 1 channel,  W2 = [0.5, -2],                   b2 = [0.3]

#include <filesystem>

namespace roomcat::testing {

struct TinyCnnFiles {
  std::filesystem::path weights;  // DIR/tiny.weights
  std::filesystem::path config;   // DIR/tiny.cfg
};

// Writes the network's two files into `dir`.
TinyCnnFiles WriteTinyCnn(const std::filesystem::path& dir);

}  // namespace roomcat::testing

#endif  // ROOMCAT_TESTS_TESTING_TINY_CNN_H_
