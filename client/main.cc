// roomcat: the command-line client.
//
//   roomcat [--server HOST:PORT] [--deadline SECONDS] [--token T] [--tls-ca PEM]
//           [--attempts N] COMMAND [ARGS]
//
// Exit codes: 0 success; 1 the command failed (the server said no, bad
// input); 2 usage error; 3 the server is up but not serving; 4 the server
// cannot be reached; 5 a call's deadline passed while the server worked.
//
// Deadlines: short calls (health, dict list/show/activate, ...) 10 s; long
// ones (sessions, categorize, upload, retrain, import, export), whose work
// grows with the room or the store, none. --deadline S sets both.

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "client/cli_commands.h"
#include "client/load_command.h"
#include "client/roomcat_client.h"
#include "client/server_commands.h"
#if ROOMCAT_CLI_MODEL
#include "client/model_commands.h"
#endif
#if ROOMCAT_CLI_EVAL
#include "client/eval_command.h"
#endif
#if ROOMCAT_CLI_SERVICE_EVAL
#include "client/service_eval.h"
#endif

namespace {

using roomcat::client::ClientOptions;
using roomcat::client::kExitOk;
using roomcat::client::kExitUsage;

void PrintUsage(std::ostream& out) {
  out << "usage: roomcat [--server HOST:PORT] [--deadline SECONDS] [--token TOKEN]\n"
         "               [--tls-ca PEM] [--attempts N] COMMAND\n"
         "  --server may list several servers, \"ipv4:H1:P1,H2:P2\" (or a DNS name of\n"
         "  replicas): calls are spread over them, and a session that fails with\n"
         "  UNAVAILABLE is streamed again, up to --attempts times in all (default 3).\n"
         "\n"
         "Talking to roomcatd (--server, default $ROOMCAT_SERVER or 127.0.0.1:50051):\n"
         "  health             server liveness, categorizer readiness, live RPCs\n"
         "  dict ...           dictionary versions: list, show, export, import, activate\n"
         "  watch [--count N]  print dictionary versions as they are created/activated\n"
         "  categorize ...     stream rooms (dataset folders) and print the answers\n"
         "  upload ...         send labelled rooms to the server's training store\n"
         "  retrain [--activate] [--from-scratch]  a new dictionary version from the stored\n"
         "                     rooms: incremental on the active one unless --from-scratch\n"
         "  load ...           bounded load test: concurrent sessions, latency, errors\n"
         "\n"
         "Offline tools (no server needed):\n"
         "  train ...          learn a dictionary file from a dataset\n"
#if ROOMCAT_CLI_EVAL
         "  eval ...           the paper's experiments with cross-validation (SPEC §11)\n"
#endif
         ;
  for (const auto& c : roomcat::client::OfflineCommands()) {
    out << "  " << c.name;
    for (std::size_t i = c.name.size(); i < 19; ++i) out << ' ';
    out << c.help << "\n";
  }
  out << "\n--deadline S bounds every call (default: 10 s for short calls, none for\n"
         "sessions, categorize, upload, retrain, import and export).\n"
         "Exit codes: 0 ok, 1 failed, 2 usage, 3 not serving, 4 unreachable,\n"
         "5 deadline exceeded (the server is up but took longer than --deadline).\n";
}

}  // namespace

int main(int argc, char** argv) {
  ClientOptions options;
  options.session_attempts = 3;  // a killed replica's session goes to another
  // A room takes as long as it takes (6-22 s seen on large rooms): long calls
  // carry no deadline unless --deadline asks for one.
  options.long_call_deadline_s = 0;
  if (const char* env = std::getenv("ROOMCAT_SERVER"); env != nullptr && *env) {
    options.address = env;
  }
  int i = 1;
  for (; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.empty() || arg[0] != '-') break;
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "roomcat: " << arg << " needs a value\n";
        std::exit(kExitUsage);
      }
      return argv[++i];
    };
    if (arg == "--server") {
      options.address = value();
    } else if (arg == "--deadline") {
      const std::string v = value();
      char* end = nullptr;
      options.deadline_s = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(options.deadline_s > 0)) {
        std::cerr << "roomcat: --deadline must be a positive number of seconds, got '" << v
                  << "'\n";
        return kExitUsage;
      }
      options.long_call_deadline_s = options.deadline_s;
    } else if (arg == "--attempts") {
      const std::string v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || n < 1 || n > 100) {
        std::cerr << "roomcat: --attempts must be a whole number in 1..100, got '" << v << "'\n";
        return kExitUsage;
      }
      options.session_attempts = static_cast<int>(n);
    } else if (arg == "--token") {
      options.token = value();
    } else if (arg == "--tls-ca") {
      options.tls_ca_path = value();
    } else if (arg == "-h" || arg == "--help") {
      PrintUsage(std::cout);
      return kExitOk;
    } else {
      std::cerr << "roomcat: unknown option '" << arg << "'\n";
      PrintUsage(std::cerr);
      return kExitUsage;
    }
  }
  if (i >= argc) {
    PrintUsage(std::cerr);
    return kExitUsage;
  }
  const std::string command = argv[i++];
  const std::vector<std::string> args(argv + i, argv + argc);
  if (command == "health") return roomcat::client::RunHealth(options, args);
  if (command == "dict") return roomcat::client::RunDict(options, args);
  if (command == "watch") return roomcat::client::RunWatch(options, args);
  if (command == "load") return roomcat::client::RunLoadCommand(options, args);
#if ROOMCAT_CLI_MODEL
  if (command == "categorize") return roomcat::client::RunCategorize(options, args);
  if (command == "train") return roomcat::client::RunTrain(args);
  if (command == "upload") return roomcat::client::RunUpload(options, args);
  if (command == "retrain") return roomcat::client::RunRetrain(options, args);
#endif
#if ROOMCAT_CLI_SERVICE_EVAL
  if (command == "eval" && roomcat::client::IsServiceExperiment(args)) {
    return roomcat::client::RunServiceEval(args);
  }
#endif
#if ROOMCAT_CLI_EVAL
  if (command == "eval") return roomcat::client::RunEvalCommand(args);
#endif
  for (const auto& c : roomcat::client::OfflineCommands()) {
    if (c.name == command) return c.run(args);
  }
  std::cerr << "roomcat: unknown command '" << command << "'\n";
  PrintUsage(std::cerr);
  return kExitUsage;
}
