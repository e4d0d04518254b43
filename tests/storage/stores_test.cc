#include <gtest/gtest.h>

#include "storage/dictionary_store.h"
#include "storage/schema.h"
#include "storage/sha256.h"
#include "storage/training_store.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::storage {
namespace {

using ::roomcat::testing::TempDir;

v1::Dictionary SmallDictionary(float seed) {
  v1::Dictionary d;
  for (const char* name : {"living_room", "corridor"}) d.add_categories()->set_name(name);
  auto* e = d.add_vision_exemplars();
  e->set_category(1);
  e->add_feature(seed);
  e->add_feature(2.0f);
  auto* l = d.add_laser_exemplars();
  l->set_category(0);
  l->mutable_graph()->add_nodes()->set_eta(0.5);
  d.set_laser_weight(0.88);
  return d;
}

struct Store {
  explicit Store(const std::filesystem::path& path)
      : db(std::move(*OpenRoomcatDatabase(path))),
        dictionaries(NewSqliteDictionaryStore(db.get())),
        training(NewSqliteTrainingStore(db.get())) {}
  std::unique_ptr<Database> db;
  std::unique_ptr<DictionaryStore> dictionaries;
  std::unique_ptr<TrainingStore> training;
};

TEST(Sha256Test, KnownVector) {
  EXPECT_EQ(Sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  Sha256 h;
  h.Update("a");
  h.Update("bc");
  EXPECT_EQ(h.HexDigest(), Sha256Hex("abc"));
}

TEST(DictionaryStoreTest, VersionsAreNumberedAndDescribed) {
  TempDir dir;
  Store s(dir / "r.db");
  auto v1 = s.dictionaries->Put(SmallDictionary(1), {.origin = "train"});
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  auto v2 = s.dictionaries->Put(SmallDictionary(2), {.parent_version = "v1", .origin = "retrain"});
  ASSERT_TRUE(v2.ok());
  EXPECT_EQ(v1->version(), "v1");
  EXPECT_EQ(v2->version(), "v2");
  EXPECT_EQ(v2->parent_version(), "v1");
  EXPECT_EQ(v2->laser_exemplars_per_category(0), 1);
  EXPECT_EQ(v2->vision_exemplars_per_category(1), 1);
  EXPECT_EQ(v2->content_sha256(), Sha256Hex(SerializeDictionary(SmallDictionary(2))));
  auto list = s.dictionaries->List();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].version(), "v1");
}

TEST(DictionaryStoreTest, IdenticalContentIsStoredOnce) {
  TempDir dir;
  Store s(dir / "r.db");
  auto a = s.dictionaries->Put(SmallDictionary(1), {});
  auto b = s.dictionaries->Put(SmallDictionary(1), {.origin = "import"});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->version(), b->version());
  EXPECT_EQ(s.dictionaries->List()->size(), 1u);
}

TEST(DictionaryStoreTest, LoadReturnsExactlyWhatWasStored) {
  TempDir dir;
  Store s(dir / "r.db");
  auto info = s.dictionaries->Put(SmallDictionary(3), {});
  ASSERT_TRUE(info.ok());
  auto d = s.dictionaries->Load(info->version());
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(SerializeDictionary(*d), SerializeDictionary(SmallDictionary(3)));
  EXPECT_EQ(s.dictionaries->Load("v9").status().code(), StatusCode::kNotFound);
}

TEST(DictionaryStoreTest, ActivationNeedsAnExistingVersionAndSurvivesRestart) {
  TempDir dir;
  {
    Store s(dir / "r.db");
    EXPECT_EQ(*s.dictionaries->ActiveVersion(), "");
    ASSERT_TRUE(s.dictionaries->Put(SmallDictionary(1), {}).ok());
    ASSERT_TRUE(s.dictionaries->Put(SmallDictionary(2), {}).ok());
    const Status missing = s.dictionaries->Activate("v7");
    EXPECT_EQ(missing.code(), StatusCode::kNotFound);
    EXPECT_NE(missing.message().find("v7"), std::string::npos);
    ASSERT_TRUE(s.dictionaries->Activate("v2").ok());
  }
  Store s(dir / "r.db");
  EXPECT_EQ(*s.dictionaries->ActiveVersion(), "v2");
  EXPECT_TRUE(s.dictionaries->GetInfo("v2")->active());
  EXPECT_FALSE(s.dictionaries->GetInfo("v1")->active());
  EXPECT_EQ(s.dictionaries->List()->size(), 2u);
}

TEST(DictionaryStoreTest, AHashMismatchedImportStoresNothing) {
  TempDir dir;
  Store s(dir / "r.db");
  const std::string bytes = SerializeDictionary(SmallDictionary(1));
  auto bad = s.dictionaries->PutSerialized(bytes, std::string(64, '0'), {.origin = "import"});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(bad.status().message().find("nothing was stored"), std::string::npos);
  EXPECT_TRUE(s.dictionaries->List()->empty());
  auto good = s.dictionaries->PutSerialized(bytes, Sha256Hex(bytes), {.origin = "import"});
  ASSERT_TRUE(good.ok()) << good.status().ToString();
  EXPECT_EQ(good->origin(), "import");
}

TEST(DictionaryStoreTest, GarbageOrInvalidContentIsRefused) {
  TempDir dir;
  Store s(dir / "r.db");
  const std::string garbage = "\xff\xff\xff not a protobuf";
  EXPECT_EQ(s.dictionaries->PutSerialized(garbage, Sha256Hex(garbage), {}).status().code(),
            StatusCode::kInvalidArgument);
  v1::Dictionary no_categories;
  EXPECT_EQ(s.dictionaries->Put(no_categories, {}).status().code(), StatusCode::kInvalidArgument);
  v1::Dictionary bad_category = SmallDictionary(1);
  bad_category.mutable_laser_exemplars(0)->set_category(5);
  const auto r = s.dictionaries->Put(bad_category, {});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("category 5"), std::string::npos);
  v1::Dictionary ragged = SmallDictionary(1);
  ragged.add_vision_exemplars()->add_feature(1.0f);
  EXPECT_EQ(s.dictionaries->Put(ragged, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(s.dictionaries->List()->empty());
}

TEST(DictionaryStoreTest, StoredVersionsAreImmutable) {
  TempDir dir;
  Store s(dir / "r.db");
  ASSERT_TRUE(s.dictionaries->Put(SmallDictionary(1), {}).ok());
  EXPECT_FALSE(s.db->Execute("UPDATE dictionaries SET content=x'00'").ok());
  EXPECT_FALSE(s.db->Execute("DELETE FROM dictionaries").ok());
  EXPECT_TRUE(s.dictionaries->Load("v1").ok());
}

TEST(DictionaryStoreTest, CorruptionOnDiskIsDetectedOnLoad) {
  TempDir dir;
  Store s(dir / "r.db");
  ASSERT_TRUE(s.dictionaries->Put(SmallDictionary(1), {}).ok());
  // Simulate bit rot behind the store's back (triggers off for the test).
  ASSERT_TRUE(s.db->Execute("DROP TRIGGER dictionaries_immutable;"
                            "UPDATE dictionaries SET content=x'0a00'")
                  .ok());
  const auto d = s.dictionaries->Load("v1");
  EXPECT_EQ(d.status().code(), StatusCode::kDataLoss) << d.status().ToString();
}

TEST(TrainingStoreTest, SessionsAndPartsRoundTrip) {
  TempDir dir;
  Store s(dir / "r.db");
  v1::TrainingSessionInfo info;
  info.set_session_id("s1");
  info.set_robot_id("r1");
  info.set_category("kitchen");
  info.set_flat_id("f1");
  ASSERT_TRUE(s.training
                  ->PutSession(info, {{Modality::kLaser, "graph-a"},
                                      {Modality::kVision, "feat-a"},
                                      {Modality::kLaser, "graph-b"}})
                  .ok());
  auto laser = s.training->LoadParts(Modality::kLaser);
  ASSERT_TRUE(laser.ok());
  ASSERT_EQ(laser->size(), 2u);
  EXPECT_EQ((*laser)[0].part.payload, "graph-a");
  EXPECT_EQ((*laser)[1].category, "kitchen");
  EXPECT_EQ((*laser)[1].flat_id, "f1");
  EXPECT_EQ(*s.training->CountParts(Modality::kVision), 1);
  EXPECT_EQ(s.training->ListSessions()->size(), 1u);
}

TEST(TrainingStoreTest, ADuplicateSessionIsRefusedAndTheOriginalKept) {
  TempDir dir;
  Store s(dir / "r.db");
  v1::TrainingSessionInfo info;
  info.set_session_id("s1");
  info.set_category("kitchen");
  ASSERT_TRUE(s.training->PutSession(info, {{Modality::kLaser, "first"}}).ok());
  info.set_category("toilet");
  const Status dup = s.training->PutSession(info, {{Modality::kLaser, "second"}});
  EXPECT_EQ(dup.code(), StatusCode::kAlreadyExists);
  auto parts = s.training->LoadParts(Modality::kLaser);
  ASSERT_EQ(parts->size(), 1u);
  EXPECT_EQ((*parts)[0].part.payload, "first");
  EXPECT_EQ((*parts)[0].category, "kitchen");
}

TEST(TrainingStoreTest, SessionIdsAreUniquePerRobotNotGlobally) {
  TempDir dir;
  Store s(dir / "r.db");
  v1::TrainingSessionInfo info;
  info.set_session_id("sec-4");
  info.set_category("kitchen");
  info.set_robot_id("robot-a");
  ASSERT_TRUE(s.training->PutSession(info, {{Modality::kLaser, "a"}}, "recorded-a").ok());
  info.set_robot_id("robot-b");
  ASSERT_TRUE(s.training->PutSession(info, {{Modality::kLaser, "b"}}, "recorded-b").ok())
      << "another robot's sec-4 is another session";
  const Status dup = s.training->PutSession(info, {}, "recorded-b2");
  EXPECT_EQ(dup.code(), StatusCode::kAlreadyExists);
  EXPECT_NE(dup.message().find("robot-b"), std::string::npos) << dup.ToString();
  EXPECT_EQ(s.training->ListSessions()->size(), 2u);
  auto parts = s.training->LoadParts(Modality::kLaser);
  ASSERT_EQ(parts->size(), 2u);
  EXPECT_EQ((*parts)[1].robot_id, "robot-b");
  // Forwarding is per (robot, session) too.
  ASSERT_TRUE(s.training->MarkForwarded("robot-a", "sec-4", 1).ok());
  auto pending = s.training->LoadUnforwarded(10);
  ASSERT_EQ(pending->size(), 1u);
  EXPECT_EQ((*pending)[0].robot_id, "robot-b");
  EXPECT_EQ(s.training->MarkForwarded("robot-c", "sec-4", 1).code(), StatusCode::kNotFound);
}

TEST(TrainingStoreTest, TheMigrationToPerRobotIdsKeepsSessionsPartsAndForwardMarks) {
  TempDir dir;
  {
    auto db = Database::Open(dir / "r.db");
    ASSERT_TRUE(db.ok());
    // Schema 5 (roomcat_sha256 is only needed by step 5 over existing rows).
    ASSERT_TRUE(Migrate(**db, kAppId, RoomcatMigrations().first(4), 1).ok());
    ASSERT_TRUE((*db)->Execute(
                         "INSERT INTO training_sessions(session_id, robot_id, category, "
                         "received_unix_ms, info, recorded) VALUES "
                         "('s1', 'robot-a', 'kitchen', 1, x'', CAST('one' AS BLOB)), "
                         "('s2', 'robot-a', 'kitchen', 2, x'', CAST('two' AS BLOB));"
                         "INSERT INTO training_parts(session_id, modality, category, part) "
                         "VALUES ('s1', 'laser', 'kitchen', x'01');"
                         "INSERT INTO upstream_forwarded(session_id, forwarded_unix_ms) "
                         "VALUES ('s1', 5);")
                    .ok());
  }
  Store s(dir / "r.db");
  EXPECT_EQ(ReadSchemaInfo(*s.db, kAppId)->version, static_cast<int>(RoomcatMigrations().size()));
  EXPECT_EQ(s.training->ListSessions()->size(), 2u);
  auto parts = s.training->LoadParts(Modality::kLaser);
  ASSERT_EQ(parts->size(), 1u);
  EXPECT_EQ((*parts)[0].robot_id, "robot-a");
  auto pending = s.training->LoadUnforwarded(10);
  ASSERT_EQ(pending->size(), 1u) << "s1 stays forwarded";
  EXPECT_EQ((*pending)[0].session_id, "s2");
  EXPECT_EQ((*pending)[0].recorded, "two") << "its sha256 was computed at migration";
  auto fk = s.db->Prepare("PRAGMA foreign_key_check");
  ASSERT_TRUE(fk.ok());
  EXPECT_FALSE(*(*fk)->Step()) << "no dangling reference after the rebuild";
}

TEST(TrainingStoreTest, SessionsNeedIdAndCategory) {
  TempDir dir;
  Store s(dir / "r.db");
  v1::TrainingSessionInfo info;
  EXPECT_EQ(s.training->PutSession(info, {}).code(), StatusCode::kInvalidArgument);
  info.set_session_id("s");
  EXPECT_EQ(s.training->PutSession(info, {}).code(), StatusCode::kInvalidArgument);
}

TEST(TrainingStoreTest, ForwardingIsRememberedAcrossRestartsAndUnknownSessionsAreRefused) {
  TempDir dir;
  {
    Store s(dir / "r.db");
    for (const char* id : {"s1", "s2", "s3"}) {
      v1::TrainingSessionInfo info;
      info.set_session_id(id);
      info.set_category("kitchen");
      info.set_received_unix_ms(id[1]);
      ASSERT_TRUE(s.training->PutSession(info, {}, std::string("recorded-") + id).ok());
    }
    auto pending = s.training->LoadUnforwarded(2);
    ASSERT_TRUE(pending.ok()) << pending.status().ToString();
    ASSERT_EQ(pending->size(), 2u);  // the limit holds, oldest first
    EXPECT_EQ((*pending)[0].session_id, "s1");
    EXPECT_EQ((*pending)[0].recorded, "recorded-s1");
    ASSERT_TRUE(s.training->MarkForwarded("", "s1", 1000).ok());
    ASSERT_TRUE(s.training->MarkForwarded("", "s1", 2000).ok());  // idempotent
    const Status unknown = s.training->MarkForwarded("", "nope", 1000);
    EXPECT_EQ(unknown.code(), StatusCode::kNotFound);
    EXPECT_NE(unknown.message().find("nope"), std::string::npos);
  }
  Store reopened(dir / "r.db");
  auto pending = reopened.training->LoadUnforwarded(10);
  ASSERT_TRUE(pending.ok());
  ASSERT_EQ(pending->size(), 2u);
  EXPECT_EQ((*pending)[0].session_id, "s2");
  EXPECT_EQ((*pending)[1].session_id, "s3");
  EXPECT_EQ(reopened.training->ListSessions()->size(), 3u);  // nothing else changed
}

}  // namespace
}  // namespace roomcat::storage
