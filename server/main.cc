// roomcatd: the roomcat categorization server.
//
//   roomcatd [--config FILE] [--listen HOST:PORT] [--db PATH] [--print-config]
//            [--check-store]
//
// Prints "roomcatd listening on HOST:PORT" on stdout once serving (with the
// chosen port when the address asks for port 0). SIGINT / SIGTERM shut down
// gracefully: health goes NOT_SERVING, in-flight calls drain until
// shutdown_grace_s, every thread is joined.

#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <thread>

#include "core/common/logging.h"
#include "server/config.h"
#include "server/server.h"
#include "storage/schema.h"
#include "storage/store_lock.h"

namespace {

constexpr char kUsage[] =
    "usage: roomcatd [--config FILE] [--listen HOST:PORT] [--db PATH] [--print-config]\n"
    "                [--check-store]\n"
    "  --config FILE    roomcat.v1.ServerOptions in protobuf text format\n"
    "  --listen ADDR    overrides listen_address (port 0 = pick a free port)\n"
    "  --db PATH        overrides database_path\n"
    "  --print-config   print the effective configuration and exit\n"
    "  --check-store    full integrity_check and every dictionary's and session's\n"
    "                   sha256, then exit: 0 sound, 2 damaged or unusable, 1 could\n"
    "                   not check (e.g. a running roomcatd holds the store)\n";

// `roomcatd --check-store`: one line per problem on stderr.
int CheckStore(const std::string& path) {
  auto lock = roomcat::storage::StoreLock::Acquire(path);
  if (!lock.ok()) {
    std::cerr << "roomcatd: cannot check: " << lock.status().ToString() << "\n";
    return 1;
  }
  auto db = roomcat::storage::OpenRoomcatDatabase(path);
  if (!db.ok()) {
    std::cerr << "roomcatd: store " << path << " cannot be used: " << db.status().ToString()
              << "\n";
    return roomcat::server::StartFailureExitCode(db.status());
  }
  auto problems = roomcat::storage::CheckStore(**db);
  if (!problems.ok()) {
    std::cerr << "roomcatd: cannot check store " << path << ": "
              << problems.status().ToString() << "\n";
    return roomcat::server::StartFailureExitCode(problems.status());
  }
  for (const auto& p : *problems) std::cerr << "roomcatd: " << path << ": " << p << "\n";
  if (!problems->empty()) {
    std::cerr << "roomcatd: store " << path << " is damaged (" << problems->size()
              << " problems)\n";
    return 2;
  }
  std::cout << "store " << path << " is sound\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using roomcat::Logger;
  std::string config_path, listen, db;
  bool print_config = false;
  bool check_store = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "roomcatd: " << flag << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--config") {
      config_path = value("--config");
    } else if (arg == "--listen") {
      listen = value("--listen");
    } else if (arg == "--db") {
      db = value("--db");
    } else if (arg == "--print-config") {
      print_config = true;
    } else if (arg == "--check-store") {
      check_store = true;
    } else if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    } else {
      std::cerr << "roomcatd: unknown argument '" << arg << "'\n" << kUsage;
      return 2;
    }
  }

  roomcat::Result<roomcat::v1::ServerOptions> options =
      config_path.empty() ? roomcat::server::ParseServerOptions("", "<defaults>")
                          : roomcat::server::LoadServerOptions(config_path);
  if (!options.ok()) {
    std::cerr << "roomcatd: " << options.status().ToString() << "\n";
    return 2;
  }
  if (!listen.empty()) options->set_listen_address(listen);
  if (!db.empty()) options->set_database_path(db);
  if (auto s = roomcat::server::ValidateServerOptions(*options); !s.ok()) {
    std::cerr << "roomcatd: " << s.ToString() << "\n";
    return 2;
  }
  if (print_config) {
    std::cout << roomcat::server::ServerOptionsToText(*options);
    return 0;
  }
  if (check_store) return CheckStore(options->database_path());

  // Block the shutdown signals in every thread; one thread waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto server = roomcat::server::RoomcatServer::Start(*options);
  if (!server.ok()) {
    Logger("server")->error("cannot start: {}", server.status().ToString());
    std::cerr << "roomcatd: " << server.status().ToString() << "\n";
    return roomcat::server::StartFailureExitCode(server.status());
  }
  std::cout << "roomcatd listening on " << (*server)->address() << std::endl;

  std::thread signal_thread([&signals, s = server->get()] {
    int sig = 0;
    sigwait(&signals, &sig);
    Logger("server")->info("received {}", sig == SIGINT ? "SIGINT" : "SIGTERM");
    s->Shutdown();
  });
  (*server)->Wait();
  // Wake the signal thread if shutdown came from elsewhere; harmless otherwise.
  pthread_kill(signal_thread.native_handle(), SIGTERM);
  signal_thread.join();
  server->reset();
  return 0;
}
