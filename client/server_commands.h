#ifndef ROOMCAT_CLIENT_SERVER_COMMANDS_H_
#define ROOMCAT_CLIENT_SERVER_COMMANDS_H_

// CLI subcommands that talk to roomcatd. Each returns the process exit code
// (client/main.cc documents them).

#include <string>
#include <vector>

#include "client/roomcat_client.h"

namespace roomcat::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitNotServing = 3;
inline constexpr int kExitUnreachable = 4;
inline constexpr int kExitDeadline = 5;  // the server answered too slowly

int ExitCodeFor(const Status& s);

int RunHealth(const ClientOptions& options, const std::vector<std::string>& args);
// dict list | show [VERSION] | export VERSION --out FILE | import FILE | activate VERSION
int RunDict(const ClientOptions& options, const std::vector<std::string>& args);
// watch [--count N]: prints dictionary events as they come.
int RunWatch(const ClientOptions& options, const std::vector<std::string>& args);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_SERVER_COMMANDS_H_
