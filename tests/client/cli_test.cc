// The roomcat CLI against a real roomcatd process on an ephemeral port.

#include <signal.h>

#include <gtest/gtest.h>

#include "tests/testing/subprocess.h"
#include "tests/testing/temp_dir.h"

namespace roomcat {
namespace {

using ::roomcat::testing::ChildProcess;
using ::roomcat::testing::RunProcess;
using ::roomcat::testing::TempDir;

// Starts roomcatd on port 0 and returns the address it printed.
std::string StartServer(ChildProcess& server) {
  auto line = server.ReadLine(30);
  EXPECT_TRUE(line.has_value()) << "roomcatd printed nothing";
  const std::string prefix = "roomcatd listening on ";
  EXPECT_EQ(line->rfind(prefix, 0), 0u) << *line;
  return line->substr(prefix.size());
}

TEST(CliTest, HealthPrintsTheServersState) {
  TempDir dir;
  ChildProcess server({ROOMCATD_BIN, "--listen", "127.0.0.1:0", "--db",
                       (dir / "roomcat.db").string()});
  const std::string address = StartServer(server);
  auto r = RunProcess({ROOMCAT_BIN, "--server", address, "--deadline", "5", "health"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("liveness     SERVING"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no active dictionary"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("GetServerInfo"), std::string::npos) << r.out;
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(30), 0) << "SIGTERM is a clean shutdown";
}

TEST(CliTest, UnreachableServerExitsFourWithAClearMessage) {
  // A port nothing listens on: bind a server, stop it, reuse its address.
  TempDir dir;
  std::string address;
  {
    ChildProcess server({ROOMCATD_BIN, "--listen", "127.0.0.1:0", "--db",
                         (dir / "roomcat.db").string()});
    address = StartServer(server);
    server.Signal(SIGINT);
    ASSERT_EQ(server.Wait(30), 0) << "SIGINT is a clean shutdown";
  }
  auto r = RunProcess({ROOMCAT_BIN, "--server", address, "--deadline", "2", "health"});
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot reach roomcatd at " + address), std::string::npos) << r.err;
}

TEST(CliTest, UsageErrorsExitTwo) {
  EXPECT_EQ(RunProcess({ROOMCAT_BIN}).exit_code, 2);
  EXPECT_EQ(RunProcess({ROOMCAT_BIN, "frobnicate"}).exit_code, 2);
  auto r = RunProcess({ROOMCAT_BIN, "--deadline", "soon", "health"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--deadline"), std::string::npos) << r.err;
  EXPECT_EQ(RunProcess({ROOMCAT_BIN, "--server", "nocolon", "health"}).exit_code, 2);
  // Checked before the dataset is read, so the missing one is not reached.
  auto penalty = RunProcess({ROOMCAT_BIN, "train", "--dataset", "/nonexistent", "--out", "m.pb",
                             "--laser-balance-std-penalty", "200"});
  EXPECT_EQ(penalty.exit_code, 2) << penalty.out << penalty.err;
  EXPECT_NE(penalty.err.find("laser_balance_std_penalty must be in [0, 100], got 200"),
            std::string::npos)
      << penalty.err;
}

TEST(CliTest, ASecondServerOnOneStoreExitsTwoNamingTheFirstAndKillNineFreesIt) {
  TempDir dir;
  const std::string db = (dir / "roomcat.db").string();
  {
    ChildProcess first({ROOMCATD_BIN, "--listen", "127.0.0.1:0", "--db", db});
    StartServer(first);
    auto second = RunProcess({ROOMCATD_BIN, "--listen", "127.0.0.1:0", "--db", db});
    EXPECT_EQ(second.exit_code, 2) << second.out << second.err;
    EXPECT_NE(second.err.find("pid " + std::to_string(first.pid())), std::string::npos)
        << second.err;
    // The check refuses too (it could not run), without touching the store.
    EXPECT_EQ(RunProcess({ROOMCATD_BIN, "--db", db, "--check-store"}).exit_code, 1);
    first.Signal(SIGKILL);
    first.Wait(30);
  }
  // A holder killed with -9 leaves no stale lock.
  ChildProcess again({ROOMCATD_BIN, "--listen", "127.0.0.1:0", "--db", db});
  StartServer(again);
}

TEST(CliTest, CheckStoreSaysSoundOrDamagedAndStartRefusesAFileThatIsNoDatabase) {
  TempDir dir;
  const std::string db = (dir / "roomcat.db").string();
  auto sound = RunProcess({ROOMCATD_BIN, "--db", db, "--check-store"});
  EXPECT_EQ(sound.exit_code, 0) << sound.out << sound.err;
  EXPECT_NE(sound.out.find("is sound"), std::string::npos) << sound.out;
  const std::string junk = (dir / "junk.db").string();
  {
    FILE* f = fopen(junk.c_str(), "w");
    for (int i = 0; i < 1000; ++i) fputs("not a database ", f);
    fclose(f);
  }
  auto checked = RunProcess({ROOMCATD_BIN, "--db", junk, "--check-store"});
  EXPECT_EQ(checked.exit_code, 2) << checked.out << checked.err;
  auto started = RunProcess({ROOMCATD_BIN, "--listen", "127.0.0.1:0", "--db", junk});
  EXPECT_EQ(started.exit_code, 2) << "systemd must not restart it: " << started.err;
  EXPECT_NE(started.err.find("not a database"), std::string::npos) << started.err;
}

TEST(CliTest, PrintConfigNeverPrintsATokenAndTheCliListsItsExitCodes) {
  TempDir dir;
  const auto conf = dir / "roomcatd.conf";
  {
    FILE* f = fopen(conf.c_str(), "w");
    fputs("auth { robot_tokens { key: \"robot-7\" value: \"hunter2\" } }\n", f);
    fclose(f);
  }
  auto r = RunProcess({ROOMCATD_BIN, "--config", conf.string(), "--print-config"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("hunter2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("robot-7"), std::string::npos) << r.out;
  auto help = RunProcess({ROOMCAT_BIN, "--help"});
  EXPECT_NE(help.out.find("5 deadline exceeded"), std::string::npos) << help.out;
}

TEST(CliTest, ServerRejectsABadConfigNamingTheField) {
  TempDir dir;
  const auto conf = dir / "roomcatd.conf";
  {
    FILE* f = fopen(conf.c_str(), "w");
    fputs("compute_threads: 2\nlisten_adress: \"127.0.0.1:0\"\n", f);
    fclose(f);
  }
  auto r = RunProcess({ROOMCATD_BIN, "--config", conf.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("listen_adress"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(":2:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace roomcat
