#ifndef ROOMCAT_CLIENT_VISION_MODEL_H_
#define ROOMCAT_CLIENT_VISION_MODEL_H_

// The vision feature extractor named on the command line (`roomcat train`,
// `roomcat eval`): `builtin` (no model file), `yolo` (the yolo-fastest-1.1
// preset of the shared data folder, docs/experiments/2026-12-13-vision-places365.md), or a
// model file read by OpenCV dnn with its network description, layer and
// input size.

#include <filesystem>
#include <optional>
#include <string>

#include "core/common/status.h"
#include "core/vision/feature_extractor.h"

namespace roomcat::client {

struct VisionModelArgs {
  std::string model = "builtin";  // builtin | yolo | a weights file
  std::string config;             // --vision-config: network description (.cfg, .prototxt)
  std::string layer;              // --vision-layer: output layer ("" = the preset's / last)
  int input_size = 0;             // --vision-input-size: square input (0 = the preset's / 227)
};

// The real-data folder: $ROOMCAT_SHARED_DATA, else `shared/data` beside the
// repository the executable was built in (build/client/roomcat →
// ../shared/data of the checkout), else ../shared/data of the working
// directory. nullopt when none is a folder.
std::optional<std::filesystem::path> SharedDataDir();

// INVALID_ARGUMENT for options that do not fit the model (a layer for
// builtin, …); NOT_FOUND, naming the path, for a missing file.
Result<vision::FeatureExtractorOptions> ResolveVisionModel(const VisionModelArgs& args);

// "--vision-model builtin|yolo|FILE [--vision-config F] [--vision-layer L]
// [--vision-input-size N]": consumes args[*i] (and its value) when it is one
// of these flags. false when it is not; an error for a flag without a value
// or a bad number.
Result<bool> ParseVisionModelFlag(const std::vector<std::string>& args, std::size_t* i,
                                  VisionModelArgs* out);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_VISION_MODEL_H_
