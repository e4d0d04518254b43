#ifndef ROOMCAT_SERVER_CONFIG_H_
#define ROOMCAT_SERVER_CONFIG_H_

// roomcatd configuration: roomcat.v1.ServerOptions in protobuf text format.
// Unknown fields and malformed values are errors naming the field and the
// line; unset fields take the defaults documented in options.proto, applied
// here in one place.

#include <filesystem>
#include <string_view>

#include "core/categorize/model.h"
#include "core/categorize/trainer.h"
#include "core/common/status.h"
#include "roomcat/v1/options.pb.h"

namespace roomcat::server {

// Parses `text` (named `source` in errors), applies defaults, validates.
Result<v1::ServerOptions> ParseServerOptions(std::string_view text,
                                             std::string_view source = "<config>");

// Reads and parses a config file.
Result<v1::ServerOptions> LoadServerOptions(const std::filesystem::path& path);

// Fills every unset field with its documented default.
void ApplyDefaults(v1::ServerOptions* options);

// Checks ranges; messages name the field ("session_limits.max_scans must be >= 1").
Status ValidateServerOptions(const v1::ServerOptions& options);

// The categorization runtime options the config describes (matching, laser,
// vision sections).
categorize::RuntimeOptions RuntimeOptionsFrom(const v1::ServerOptions& options);

// The trainer's options the config describes (its runtime from
// RuntimeOptionsFrom, the fusion weight, the learning section): what every
// retrain of this server, incremental or from scratch, uses.
categorize::TrainerOptions TrainerOptionsFrom(const v1::ServerOptions& options);

// `options` in protobuf text format (for `roomcatd --print-config`), every
// token (auth's and upstream's) replaced by kRedacted.
inline constexpr char kRedacted[] = "<redacted>";
std::string ServerOptionsToText(const v1::ServerOptions& options);

// No empty or shared tokens across robot_tokens and operator_tokens; every
// relay has a robot token.
Status ValidateAuthOptions(const v1::AuthOptions& auth);

// `auth` with auth.tokens_file read and merged in (tokens_file cleared),
// validated. NOT_FOUND when the file cannot be read; INVALID_ARGUMENT, never
// quoting the file, when it is malformed, repeats a name or shares a token.
Result<v1::AuthOptions> EffectiveAuthOptions(const v1::AuthOptions& auth);

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_CONFIG_H_
