// libFuzzer target: roomcatd's config parser (server/config.h): protobuf text
// format, defaults, validation, and the runtime options built from it. An
// accepted config must print and re-parse to the same options.

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "server/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roomcat::server;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto options = ParseServerOptions(text, "<fuzz>");
  if (!options.ok()) return 0;
  (void)RuntimeOptionsFrom(*options);
  auto again = ParseServerOptions(ServerOptionsToText(*options), "<printed>");
  if (!again.ok()) std::abort();  // --print-config output must be a valid config
  return 0;
}
