// One store, one server, and a store that is damaged is refused or skipped,
// never used (SPEC §12).

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

#include "storage/schema.h"
#include "storage/sha256.h"
#include "storage/store_lock.h"
#include "storage/training_store.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::storage {
namespace {

using ::roomcat::testing::TempDir;

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(StoreLockTest, ASecondHolderIsRefusedNamingTheFirstsPid) {
  TempDir dir;
  auto first = StoreLock::Acquire(dir / "r.db");
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  auto second = StoreLock::Acquire(dir / "r.db");
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(Contains(second.status().message(), "pid " + std::to_string(getpid())))
      << second.status().ToString();
  // Another spelling of the same path shares the lock.
  auto third = StoreLock::Acquire(dir / "." / "r.db");
  EXPECT_FALSE(third.ok());
  first->reset();
  EXPECT_TRUE(StoreLock::Acquire(dir / "r.db").ok()) << "released with its holder";
}

TEST(StoreLockTest, AHolderKilledWithSigkillLeavesNoStaleLock) {
  TempDir dir;
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto lock = StoreLock::Acquire(dir / "r.db");
    const char c = lock.ok() ? 'y' : 'n';
    (void)!write(ready[1], &c, 1);
    for (;;) pause();
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'y');
  auto refused = StoreLock::Acquire(dir / "r.db");
  ASSERT_FALSE(refused.ok());
  EXPECT_TRUE(Contains(refused.status().message(), "pid " + std::to_string(child)))
      << refused.status().ToString();
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  close(ready[0]);
  close(ready[1]);
  auto after = StoreLock::Acquire(dir / "r.db");
  EXPECT_TRUE(after.ok()) << after.status().ToString();
}

TEST(StoreIntegrityTest, AFileThatIsNotADatabaseIsDataLoss) {
  TempDir dir;
  std::ofstream(dir / "r.db") << std::string(8192, 'x');
  auto db = OpenRoomcatDatabase(dir / "r.db");
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.status().code(), StatusCode::kDataLoss) << db.status().ToString();
  EXPECT_TRUE(Contains(db.status().message(), "not a database")) << db.status().ToString();
}

v1::TrainingSessionInfo Info(const std::string& robot, const std::string& id) {
  v1::TrainingSessionInfo info;
  info.set_robot_id(robot);
  info.set_session_id(id);
  info.set_category("kitchen");
  return info;
}

TEST(StoreIntegrityTest, GarbageOverAMiddlePageFailsTheQuickCheck) {
  TempDir dir;
  {
    auto db = OpenRoomcatDatabase(dir / "r.db");
    ASSERT_TRUE(db.ok());
    auto training = NewSqliteTrainingStore(db->get());
    for (int i = 0; i < 200; ++i) {
      ASSERT_TRUE(training->PutSession(Info("r1", "s" + std::to_string(i)), {},
                                       std::string(600, static_cast<char>('a' + i % 26)))
                      .ok());
    }
    ASSERT_TRUE(QuickCheckStore(**db).ok());
    ASSERT_TRUE((*db)->Execute("PRAGMA wal_checkpoint(TRUNCATE)").ok());
  }
  const auto size = std::filesystem::file_size(dir / "r.db");
  ASSERT_GT(size, 20u * 4096);
  {
    std::fstream f(dir / "r.db", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>((size / 4096 / 2) * 4096));
    const std::string garbage(4096, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  auto db = OpenRoomcatDatabase(dir / "r.db");
  ASSERT_TRUE(db.ok()) << "the header is intact: " << db.status().ToString();
  const Status quick = QuickCheckStore(**db);
  EXPECT_EQ(quick.code(), StatusCode::kDataLoss) << quick.ToString();
  EXPECT_TRUE(Contains(quick.message(), "quick_check")) << quick.ToString();
  auto problems = CheckStore(**db);
  ASSERT_TRUE(problems.ok());
  EXPECT_FALSE(problems->empty());
}

TEST(StoreIntegrityTest, ASessionWhoseBytesChangedIsSkippedAndReported) {
  TempDir dir;
  auto db = OpenRoomcatDatabase(dir / "r.db");
  ASSERT_TRUE(db.ok());
  auto training = NewSqliteTrainingStore(db->get());
  ASSERT_TRUE(training->PutSession(Info("r1", "good"), {}, "recorded-good").ok());
  ASSERT_TRUE(training->PutSession(Info("r1", "bad"), {}, "recorded-bad").ok());
  EXPECT_TRUE(CheckStore(**db)->empty());
  // Bytes flipped in place (the same length, so only the hash can tell).
  ASSERT_TRUE((*db)->Execute("UPDATE training_sessions SET recorded = "
                             "CAST('recorded-BAD' AS BLOB) WHERE session_id = 'bad'")
                  .ok());
  auto recorded = training->LoadRecordedSessions();
  ASSERT_TRUE(recorded.ok());
  ASSERT_EQ(recorded->size(), 1u);
  EXPECT_EQ((*recorded)[0], "recorded-good");
  auto pending = training->LoadUnforwarded(1);
  ASSERT_TRUE(pending.ok());
  ASSERT_EQ(pending->size(), 1u) << "a corrupt session is not forwarded either";
  EXPECT_EQ((*pending)[0].session_id, "good") << "nor does it take an intact one's place";
  auto problems = CheckStore(**db);
  ASSERT_TRUE(problems.ok());
  ASSERT_EQ(problems->size(), 1u);
  EXPECT_TRUE(Contains((*problems)[0], "'bad'")) << (*problems)[0];
}

TEST(StoreIntegrityTest, AMigratedStoreHashesItsOldSessions) {
  TempDir dir;
  {
    auto db = Database::Open(dir / "r.db");
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(Migrate(**db, kAppId, RoomcatMigrations().first(4), 1).ok());
    ASSERT_TRUE((*db)->Execute("INSERT INTO training_sessions(session_id, robot_id, category, "
                               "received_unix_ms, info, recorded) VALUES('old', 'r1', "
                               "'kitchen', 1, x'', CAST('old-bytes' AS BLOB))")
                    .ok());
  }
  auto db = OpenRoomcatDatabase(dir / "r.db");
  ASSERT_TRUE(db.ok()) << db.status().ToString();
  auto stmt = (*db)->Prepare("SELECT recorded_sha256 FROM training_sessions");
  ASSERT_TRUE(stmt.ok());
  ASSERT_TRUE(*(*stmt)->Step());
  EXPECT_EQ((*stmt)->ColumnText(0), Sha256Hex("old-bytes"));
  stmt->reset();
  auto recorded = NewSqliteTrainingStore(db->get())->LoadRecordedSessions();
  ASSERT_TRUE(recorded.ok());
  EXPECT_EQ(recorded->size(), 1u);
}

}  // namespace
}  // namespace roomcat::storage
