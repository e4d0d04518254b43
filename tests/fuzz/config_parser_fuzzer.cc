// libFuzzer target: roomcatd's config parser (server/config.h): protobuf text
// format, defaults, validation, and the runtime options built from it. An
// accepted config without secrets must print and re-parse: --print-config
// redacts tokens, and a redacted token is refused on purpose (it would
// otherwise become a real token).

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
  roomcat::v1::ServerOptions secretless = *options;
  secretless.mutable_auth()->clear_robot_tokens();
  secretless.mutable_auth()->clear_operator_tokens();
  secretless.mutable_auth()->clear_relay_robots();
  secretless.mutable_upstream()->clear_token();
  auto again = ParseServerOptions(ServerOptionsToText(secretless), "<printed>");
  if (!again.ok()) std::abort();  // --print-config output must be a valid config
  return 0;
}
