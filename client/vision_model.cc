#include "client/vision_model.h"

#include <unistd.h>

#include <cstdlib>
#include <system_error>

#include "client/parse_number.h"

namespace roomcat::client {
namespace fs = std::filesystem;

std::optional<fs::path> SharedDataDir() {
  if (const char* env = std::getenv("ROOMCAT_SHARED_DATA"); env != nullptr && *env) {
    if (fs::is_directory(env)) return fs::path(env);
    return std::nullopt;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // <checkout>/build/client/roomcat: the checkout is two folders up.
    for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path();
         dir = dir.parent_path()) {
      if (fs::exists(dir / "CMakeLists.txt") && fs::exists(dir / "proto" / "roomcat")) {
        const fs::path p = dir.parent_path() / "shared" / "data";
        if (fs::is_directory(p)) return p;
        break;
      }
    }
  }
  const fs::path cwd = fs::path("..") / "shared" / "data";
  if (fs::is_directory(cwd)) return fs::absolute(cwd);
  return std::nullopt;
}

Result<vision::FeatureExtractorOptions> ResolveVisionModel(const VisionModelArgs& args) {
  vision::FeatureExtractorOptions out;
  auto& o = out.dnn;
  if (args.model == "builtin") {
    if (!args.config.empty() || !args.layer.empty() || args.input_size != 0) {
      return InvalidArgumentError(
          "--vision-config, --vision-layer and --vision-input-size need a CNN "
          "(--vision-model yolo or a model file), not the built-in descriptor");
    }
    return out;
  }
  if (args.model == "yolo") {
    const auto shared = SharedDataDir();
    const fs::path dir = (shared ? *shared : fs::path("../shared/data")) / "models" /
                         "yolo-fastest-1.1";
    if (!fs::exists(dir / "yolo-fastest-1.1.weights")) {
      return NotFoundError("--vision-model yolo needs " + (dir / "yolo-fastest-1.1.weights").string() +
                           " (set ROOMCAT_SHARED_DATA to the data folder, or use "
                           "--vision-model builtin)");
    }
    o.model_path = (dir / "yolo-fastest-1.1.weights").string();
    o.config_path = (dir / "yolo-fastest-1.1.cfg").string();
    o.output_layer = "leaky_105";  // docs/experiments/2026-12-13-vision-places365.md
    o.input_width = o.input_height = 224;
    o.scale = 1.0 / 255.0;
    o.swap_rb = true;
    o.global_average_pool = true;
    o.l2_normalize = true;
  } else {
    if (!fs::exists(args.model)) {
      return NotFoundError("--vision-model " + args.model +
                           ": no such file (builtin, yolo or a model file)");
    }
    o.model_path = args.model;
    o.global_average_pool = true;
    o.l2_normalize = true;
  }
  if (!args.config.empty()) {
    if (!fs::exists(args.config)) return NotFoundError("--vision-config " + args.config + ": no such file");
    o.config_path = args.config;
  }
  if (!args.layer.empty()) o.output_layer = args.layer;
  if (args.input_size != 0) o.input_width = o.input_height = args.input_size;
  RC_RETURN_IF_ERROR(out.Validate().WithContext("--vision-model " + args.model));
  return out;
}

Result<bool> ParseVisionModelFlag(const std::vector<std::string>& args, std::size_t* i,
                                  VisionModelArgs* out) {
  const std::string& flag = args[*i];
  if (flag != "--vision-model" && flag != "--vision-config" && flag != "--vision-layer" &&
      flag != "--vision-input-size") {
    return false;
  }
  if (*i + 1 >= args.size()) return InvalidArgumentError(flag + " needs a value");
  const std::string& v = args[++*i];
  if (flag == "--vision-model") {
    out->model = v;
  } else if (flag == "--vision-config") {
    out->config = v;
  } else if (flag == "--vision-layer") {
    out->layer = v;
  } else {
    long n = 0;
    if (!ParseNumber(v, &n) || n < 8 || n > 4096) {
      return InvalidArgumentError("--vision-input-size " + v + ": a whole number of pixels in [8, 4096]");
    }
    out->input_size = static_cast<int>(n);
  }
  return true;
}

}  // namespace roomcat::client
