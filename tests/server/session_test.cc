// The categorization path end to end through the service: a small procedural
// dataset is simulated and trained on once; rooms are then streamed through
// the Session RPC and compared with the offline pipeline.

#include <future>
#include <limits>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "core/categorize/recall_balance.h"
#include "core/categorize/trainer.h"
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"
#include "server/config.h"
#include "server/server.h"
#include "storage/dictionary_store.h"
#include "storage/schema.h"
#include "storage/training_store.h"
#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tiny_cnn.h"

namespace roomcat::server {
namespace {

using ::roomcat::testing::TempDir;

constexpr int kTourScans = 80;

// `laser` adds fields to the laser block, e.g. "balance: true".
v1::ServerOptions Options(const std::filesystem::path& db, const std::string& laser = "") {
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 2\n"
                              "laser { tour_length: 80 " + laser + " }\n");
  EXPECT_TRUE(o.ok()) << o.status().ToString();
  o->set_database_path(db.string());
  return *o;
}

class SessionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    auto rooms = roomcat::testing::BuildProceduralRooms(
        *dir_ / "dataset", {.seed = 7, .scans_per_tour = kTourScans});
    ASSERT_TRUE(rooms.ok()) << rooms.status().ToString();
    rooms_ = new std::vector<sim::DatasetRoom>(std::move(*rooms));
    categorize::TrainerOptions options;
    options.runtime = RuntimeOptionsFrom(Options("unused"));
    ThreadPool pool({.num_threads = 2});
    auto model = categorize::TrainModel(roomcat::testing::TrainingRoomsOf(*rooms_),
                                        CategorySet::Default(), options, &pool);
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    ASSERT_TRUE(model->has_laser());
    model_ = new categorize::RoomModel(std::move(*model));
    dictionary_ = new std::string(storage::SerializeDictionary(categorize::ModelToProto(*model_)));
  }
  // A dictionary of the even rooms only (one per category: rooms are sorted
  // by category), trained on first use: only one test needs it.
  static const std::string& HalfDictionary() {
    if (half_dictionary_ == nullptr) {
      const auto half =
          roomcat::testing::TrainingRoomsOf(*rooms_, [](std::size_t i) { return i % 2 == 0; });
      categorize::TrainerOptions options;
      options.runtime = RuntimeOptionsFrom(Options("unused"));
      ThreadPool pool({.num_threads = 2});
      auto model = categorize::TrainModel(half, CategorySet::Default(), options, &pool);
      EXPECT_TRUE(model.ok()) << model.status().ToString();
      half_dictionary_ = new std::string(
          model.ok() ? storage::SerializeDictionary(categorize::ModelToProto(*model)) : "");
    }
    return *half_dictionary_;
  }
  static void TearDownTestSuite() {
    delete half_dictionary_;
    half_dictionary_ = nullptr;
    delete dictionary_;
    delete model_;
    delete rooms_;
    delete dir_;
  }

  // A server with the trained dictionary (by default the one of every room)
  // active as v1.
  std::unique_ptr<RoomcatServer> ServerWithDictionary(const TempDir& db_dir,
                                                      const std::string* dictionary = nullptr) {
    auto server = RoomcatServer::Start(Options(db_dir / "roomcat.db"));
    EXPECT_TRUE(server.ok()) << server.status().ToString();
    client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 120});
    auto info = c.ImportDictionary(dictionary ? *dictionary : *dictionary_, {});
    EXPECT_TRUE(info.ok()) << info.status().ToString();
    EXPECT_TRUE(c.ActivateDictionary(info->version()).ok());
    return std::move(*server);
  }

  static v1::RecordedSession Recorded(const sim::DatasetRoom& room) {
    v1::RecordedSession r = sensor::ToProto(room.session);
    r.mutable_start()->clear_category();
    return r;
  }

  static TempDir* dir_;
  static std::vector<sim::DatasetRoom>* rooms_;
  static categorize::RoomModel* model_;
  static std::string* dictionary_;       // trained on every room
  static std::string* half_dictionary_;  // trained on the even rooms
};

TempDir* SessionTest::dir_ = nullptr;
std::vector<sim::DatasetRoom>* SessionTest::rooms_ = nullptr;
categorize::RoomModel* SessionTest::model_ = nullptr;
std::string* SessionTest::dictionary_ = nullptr;
std::string* SessionTest::half_dictionary_ = nullptr;

TEST_F(SessionTest, StreamedAnswerEqualsTheOfflinePipeline) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 120});
  ThreadPool pool({.num_threads = 1});
  auto runtime = categorize::ModelRuntime::Create(
      std::make_shared<const categorize::RoomModel>(*model_),
      RuntimeOptionsFrom(Options("unused")), &pool);
  ASSERT_TRUE(runtime.ok()) << runtime.status().ToString();
  for (std::size_t r = 0; r < rooms_->size(); r += 5) {
    const auto& room = (*rooms_)[r];
    int progress = 0;
    auto streamed = c.StreamSession(Recorded(room), [&](const v1::SessionUpdate& u) {
      // A tour that gives no LMVG sends a warning instead of a vote.
      if (u.has_progress() && u.progress().warnings_size() == 0) ++progress;
    });
    ASSERT_TRUE(streamed.ok()) << streamed.status().ToString();
    auto offline = categorize::CategorizeSession(**runtime, room.session);
    ASSERT_TRUE(offline.ok());
    EXPECT_EQ(streamed->lmvgs(), offline->lmvgs) << room.metadata.room_id();
    EXPECT_EQ(streamed->images(), offline->images);
    EXPECT_EQ(progress, offline->lmvgs + offline->images) << "one update per LMVG and image";
    ASSERT_EQ(streamed->fused().probabilities_size(), 6);
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(streamed->fused().probabilities(k).probability(), offline->fused.p[k], 1e-9)
          << room.metadata.room_id() << " category " << k;
      EXPECT_NEAR(streamed->laser().probabilities(k).probability(), offline->laser.p[k], 1e-9);
    }
    EXPECT_EQ(streamed->dictionary_version(), "v1");
    auto oneshot = c.Categorize(Recorded(room));
    ASSERT_TRUE(oneshot.ok()) << oneshot.status().ToString();
    EXPECT_EQ(oneshot->fused().map_category(), streamed->fused().map_category());
  }
}

TEST_F(SessionTest, WithTheRecallBalanceOnTheStreamedLaserAnswerIsTheBalancedOne) {
  // The learned weights may be near 1 on these few rooms: the mean vote's
  // are set by hand, so that ignoring them would show.
  categorize::RoomModel balanced = *model_;
  balanced.fusion.clear();  // about the laser balance: w is the dictionary's laser_weight
  std::vector<double>* weights = nullptr;
  for (auto& b : balanced.laser_balance) {
    if (b.vote == categorize::LaserVote::kMean && !b.temperature) weights = &b.weight;
  }
  ASSERT_NE(weights, nullptr);
  weights->assign(6, 1.0);
  (*weights)[0] = std::exp(1.5);
  const std::vector<double>* balance = weights;
  TempDir db;
  auto server = RoomcatServer::Start(Options(db / "roomcat.db", "balance: true"));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 120});
  auto info = c.ImportDictionary(
      storage::SerializeDictionary(categorize::ModelToProto(balanced)), {});
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  ASSERT_TRUE(c.ActivateDictionary(info->version()).ok());
  // What the server must answer: the paper's pipeline, then the
  // dictionary's balance for the mean vote on the room's laser answer.
  ThreadPool pool({.num_threads = 1});
  categorize::RuntimeOptions paper = RuntimeOptionsFrom(Options("unused"));
  paper.laser_balance = categorize::LearnedUse::kOff;
  paper.fusion_weight = categorize::LearnedUse::kOff;
  paper.fused_balance = categorize::LearnedUse::kOff;
  auto plain = categorize::ModelRuntime::Create(
      std::make_shared<const categorize::RoomModel>(*model_), paper, &pool);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  double moved = 0;
  for (std::size_t r = 0; r < rooms_->size(); r += 7) {
    const auto& room = (*rooms_)[r];
    auto streamed = c.StreamSession(Recorded(room), nullptr);
    ASSERT_TRUE(streamed.ok()) << streamed.status().ToString();
    auto offline = categorize::CategorizeSession(**plain, room.session);
    ASSERT_TRUE(offline.ok());
    auto laser = categorize::ApplyRecallBalance(offline->laser, *balance);
    ASSERT_TRUE(laser.ok());
    auto fused = categorize::Fuse(*laser, offline->vision, model_->laser_weight);
    ASSERT_TRUE(fused.ok());
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(streamed->laser().probabilities(k).probability(), laser->p[k], 1e-9)
          << room.metadata.room_id() << " category " << k;
      EXPECT_NEAR(streamed->fused().probabilities(k).probability(), fused->p[k], 1e-9);
      moved = std::max(moved, std::abs(laser->p[k] - offline->laser.p[k]));
    }
  }
  EXPECT_GT(moved, 1e-3) << "the balance should change the laser answer";
  // A dictionary without a balance is refused at activation, naming the fix.
  categorize::RoomModel old = balanced;
  old.laser_balance.clear();
  auto old_info =
      c.ImportDictionary(storage::SerializeDictionary(categorize::ModelToProto(old)), {});
  ASSERT_TRUE(old_info.ok()) << old_info.status().ToString();
  auto refused = c.ActivateDictionary(old_info->version());
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("turn laser.balance off"), std::string::npos)
      << refused.status().message();
  // A stored weight out of bounds is stored as sent (the bytes are the
  // client's) but refused at activation by name; the active version stays
  // and answers as before.
  categorize::RoomModel bad = balanced;
  for (auto& b : bad.laser_balance) b.weight[2] = 0.0;
  auto bad_info =
      c.ImportDictionary(storage::SerializeDictionary(categorize::ModelToProto(bad)), {});
  ASSERT_TRUE(bad_info.ok()) << bad_info.status().ToString();
  auto bad_refused = c.ActivateDictionary(bad_info->version());
  ASSERT_FALSE(bad_refused.ok());
  EXPECT_EQ(bad_refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_refused.status().message().find("weight of bathroom = 0; it must be in [1e-6, "
                                                "1e6]"),
            std::string::npos)
      << bad_refused.status().message();
  EXPECT_EQ(c.GetDictionary("")->version(), info->version());
  const auto& room = (*rooms_)[0];
  auto again = c.StreamSession(Recorded(room), nullptr);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  auto offline = categorize::CategorizeSession(**plain, room.session);
  ASSERT_TRUE(offline.ok());
  auto laser = categorize::ApplyRecallBalance(offline->laser, *balance);
  ASSERT_TRUE(laser.ok());
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(again->laser().probabilities(k).probability(), laser->p[k], 1e-9) << k;
  }
}

TEST_F(SessionTest, SixteenConcurrentSessionsAllFinish) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  std::vector<std::future<Status>> sessions;
  for (int i = 0; i < 16; ++i) {
    sessions.push_back(std::async(std::launch::async, [&, i] {
      client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 300});
      v1::RecordedSession r = Recorded((*rooms_)[i % rooms_->size()]);
      r.mutable_start()->set_session_id("concurrent-" + std::to_string(i));
      r.clear_images();  // laser only keeps this test quick
      return c.StreamSession(r).status();
    }));
  }
  int ok = 0, exhausted = 0;
  for (auto& s : sessions) {
    const Status st = s.get();
    if (st.ok()) ++ok;
    else if (st.code() == StatusCode::kResourceExhausted) ++exhausted;
    else ADD_FAILURE() << st.ToString();
  }
  EXPECT_EQ(ok + exhausted, 16);
  EXPECT_GT(ok, 0);
}

// Sends `messages` on a raw Session stream and returns how it ended.
grpc::Status RawSession(RoomcatServer& server, const std::vector<v1::SessionRequest>& messages,
                        bool over_tcp = false) {
  auto stub = v1::RoomCategorizer::NewStub(
      over_tcp ? grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials())
               : server.InProcessChannel());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = stub->Session(&ctx);
  // Read while writing, as a client does: over the in-process transport a
  // write completes only when the server reads it, and a server that has
  // failed the stream reads no more, so write-then-read could stall until
  // the deadline whenever the failure comes before the last write (seen
  // under TSan's timing: "corrupt image" got DEADLINE_EXCEEDED).
  std::thread reader([&stream] {
    v1::SessionUpdate u;
    while (stream->Read(&u)) {
    }
  });
  for (const auto& m : messages) {
    if (!stream->Write(m)) break;
  }
  stream->WritesDone();
  reader.join();
  return stream->Finish();
}

v1::SessionRequest Start(const std::string& version = "") {
  v1::SessionRequest r;
  r.mutable_start()->set_robot_id("r2d2");
  r.mutable_start()->set_dictionary_version(version);
  return r;
}

v1::SessionRequest Scan(const sim::DatasetRoom& room, int i) {
  v1::SessionRequest r;
  *r.mutable_scan() = sensor::ToProto(room.session.scans[i]);
  return r;
}

v1::SessionRequest End() {
  v1::SessionRequest r;
  r.mutable_end();
  return r;
}

// An odometry message at `seconds`, at the origin.
v1::SessionRequest Odometry(double seconds) {
  v1::SessionRequest r;
  auto* stamp = r.mutable_odometry()->mutable_header()->mutable_stamp();
  stamp->set_sec(static_cast<int64_t>(seconds));
  stamp->set_nanosec(static_cast<uint32_t>((seconds - static_cast<int>(seconds)) * 1e9));
  r.mutable_odometry()->mutable_pose();
  return r;
}

TEST_F(SessionTest, BadInputGetsASpecificStatusAndMessage) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  const auto& room = rooms_->front();
  struct Case {
    const char* name;
    std::vector<v1::SessionRequest> messages;
    grpc::StatusCode code;
    const char* message;
  };
  v1::SessionRequest short_scan = Scan(room, 0);
  short_scan.mutable_scan()->mutable_ranges()->RemoveLast();
  v1::SessionRequest nan_angle = Scan(room, 0);
  nan_angle.mutable_scan()->set_angle_increment(std::nanf(""));
  v1::SessionRequest late = Scan(room, 0);
  v1::SessionRequest early = Scan(room, 1);
  late.mutable_scan()->mutable_header()->mutable_stamp()->set_sec(1000);
  early.mutable_scan()->mutable_header()->mutable_stamp()->set_sec(999);
  v1::SessionRequest huge;
  huge.mutable_image_chunk()->set_image_id("a");
  huge.mutable_image_chunk()->set_total_bytes(1ull << 40);
  v1::SessionRequest corrupt;
  corrupt.mutable_image_chunk()->set_image_id("b");
  corrupt.mutable_image_chunk()->mutable_metadata()->mutable_encoded()->set_format("jpeg");
  corrupt.mutable_image_chunk()->set_data("\xff\xd8 not really a jpeg");
  corrupt.mutable_image_chunk()->set_last(true);
  v1::SessionRequest empty;
  const Case cases[] = {
      {"scan before start", {Scan(room, 0)}, grpc::StatusCode::FAILED_PRECONDITION, "start"},
      {"two starts", {Start(), Start()}, grpc::StatusCode::INVALID_ARGUMENT, "second `start`"},
      {"no robot id", {v1::SessionRequest()}, grpc::StatusCode::FAILED_PRECONDITION, "start"},
      {"ranges vs angles", {Start(), short_scan}, grpc::StatusCode::INVALID_ARGUMENT, "scan 0"},
      {"NaN angle", {Start(), nan_angle}, grpc::StatusCode::INVALID_ARGUMENT, "scan 0"},
      {"stamps backwards", {Start(), late, early}, grpc::StatusCode::INVALID_ARGUMENT, "before"},
      {"after end", {Start(), End(), Scan(room, 0)}, grpc::StatusCode::INVALID_ARGUMENT,
       "after the session's `end`"},
      {"no messages", {}, grpc::StatusCode::FAILED_PRECONDITION, "without a `start`"},
      {"odometry backwards", {Start(), Odometry(5.0), Odometry(4.5)},
       grpc::StatusCode::INVALID_ARGUMENT, "stamp 4.5"},
      {"oversized image", {Start(), huge}, grpc::StatusCode::RESOURCE_EXHAUSTED,
       "max_image_bytes"},
      {"corrupt image", {Start(), corrupt, End()}, grpc::StatusCode::INVALID_ARGUMENT, "image b"},
      {"unknown version", {Start("v99")}, grpc::StatusCode::NOT_FOUND,
       "dictionary v99 does not exist"},
      {"empty message", {Start(), empty}, grpc::StatusCode::INVALID_ARGUMENT, "empty"},
      {"no end", {Start(), Scan(room, 0)}, grpc::StatusCode::INVALID_ARGUMENT, "without an `end`"},
  };
  for (const Case& c : cases) {
    const grpc::Status s = RawSession(*server, c.messages);
    EXPECT_EQ(s.error_code(), c.code) << c.name << ": " << s.error_message();
    EXPECT_NE(s.error_message().find(c.message), std::string::npos)
        << c.name << ": " << s.error_message();
  }
  // Nothing above disturbed the store: the dictionary is intact and active.
  client::RoomcatClient cl(server->InProcessChannel(), {.deadline_s = 30});
  EXPECT_EQ(cl.ListDictionaries()->active_version(), "v1");
  EXPECT_EQ(cl.ExportDictionary("v1")->second, *dictionary_);
}

// Issue 25: a lost return is no return, whatever the value a driver writes;
// a session whose laser gives nothing says why, in a progress warning as soon
// as a tour is known to give no LMVG, and in the final answer.
TEST_F(SessionTest, LostReturnsAreNoReturnsAndAnEmptyLaserAnswerSaysWhy) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 120});
  const auto& room = rooms_->front();
  auto clean = c.StreamSession(Recorded(room));
  ASSERT_TRUE(clean.ok()) << clean.status().ToString();
  ASSERT_GT(clean->lmvgs(), 0);
  for (float v : {std::numeric_limits<float>::infinity(), std::nanf(""),
                  -std::numeric_limits<float>::infinity(), -1.0f, 1e6f}) {
    v1::RecordedSession holed = Recorded(room);
    holed.clear_images();
    for (auto& scan : *holed.mutable_scans()) {
      for (int i = 0; i < scan.ranges_size(); i += 7) scan.set_ranges(i, v);
    }
    auto a = c.StreamSession(holed);
    ASSERT_TRUE(a.ok()) << v << ": " << a.status().ToString();
    EXPECT_EQ(a->lmvgs(), clean->lmvgs()) << "every 7th range " << v;
    EXPECT_TRUE(a->laser().available());
    EXPECT_EQ(a->laser().reason(), "");
    EXPECT_FALSE(a->vision().available());
    EXPECT_EQ(a->vision().reason(), "no images");
  }
  // A blinded laser: every scan accepted, no LMVG, and the reason.
  v1::RecordedSession blind = Recorded(room);
  blind.clear_images();
  for (auto& scan : *blind.mutable_scans()) {
    for (int i = 0; i < scan.ranges_size(); ++i) {
      scan.set_ranges(i, std::numeric_limits<float>::infinity());
    }
  }
  std::vector<std::string> warnings;
  int votes = 0;
  auto b = c.StreamSession(blind, [&](const v1::SessionUpdate& u) {
    if (!u.has_progress()) return;
    if (u.progress().warnings_size() == 0) ++votes;
    for (const auto& w : u.progress().warnings()) warnings.push_back(w);
    EXPECT_FALSE(u.progress().laser().reason().empty());
  });
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->lmvgs(), 0);
  EXPECT_EQ(votes, 0);
  // One warning per tour: every tour of the clean room, voting or not.
  ASSERT_EQ(static_cast<int>(warnings.size()), clean->lmvgs() + clean->warnings_size());
  EXPECT_NE(warnings[0].find("too few valid ranges (0.0 %"), std::string::npos) << warnings[0];
  EXPECT_EQ(b->warnings_size(), static_cast<int>(warnings.size()));
  EXPECT_FALSE(b->laser().available());
  EXPECT_NE(b->laser().reason().find("no LMVG: tour @0 ("), std::string::npos)
      << b->laser().reason();
  EXPECT_NE(b->laser().reason().find("too few valid ranges"), std::string::npos);
  EXPECT_FALSE(b->fused().available());
  EXPECT_EQ(b->fused().reason(), "neither laser nor vision answered");
  EXPECT_EQ(b->fused().map_category(), "");
  // The one-shot RPC gives the same reason.
  auto one = c.Categorize(blind);
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  EXPECT_EQ(one->laser().reason(), b->laser().reason());
  // No scans at all.
  v1::RecordedSession none = Recorded(room);
  none.clear_images();
  none.clear_scans();
  none.clear_odometry();
  auto n = c.StreamSession(none);
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  EXPECT_EQ(n->laser().reason(), "no LMVG: no scans");
  ASSERT_EQ(n->warnings_size(), 1);
  EXPECT_EQ(n->warnings(0), "no scans");
  // Impossible geometry stays INVALID_ARGUMENT naming the field.
  v1::SessionRequest zero_step = Scan(room, 0), fov = Scan(room, 0), ranges = Scan(room, 0);
  zero_step.mutable_scan()->set_angle_increment(0.0f);
  fov.mutable_scan()->set_angle_min(-4.0f);
  fov.mutable_scan()->set_angle_max(4.0f);
  fov.mutable_scan()->set_angle_increment(8.0f / (fov.scan().ranges_size() - 1));
  ranges.mutable_scan()->set_range_min(6.0f);
  ranges.mutable_scan()->set_range_max(5.0f);
  const std::pair<v1::SessionRequest, const char*> bad[] = {
      {zero_step, "angle_increment"}, {fov, "field of view"}, {ranges, "range_max"}};
  for (const auto& [msg, field] : bad) {
    const grpc::Status s = RawSession(*server, {Start(), msg, End()});
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << field;
    EXPECT_NE(s.error_message().find(field), std::string::npos) << s.error_message();
    EXPECT_NE(s.error_message().find("scan 0"), std::string::npos) << s.error_message();
  }
}

TEST_F(SessionTest, WithoutAnActiveDictionarySessionsAreRefused) {
  TempDir db;
  auto server = RoomcatServer::Start(Options(db / "roomcat.db"));
  ASSERT_TRUE(server.ok());
  const grpc::Status s = RawSession(**server, {Start(), End()});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("no dictionary is active"), std::string::npos);
}

TEST_F(SessionTest, UploadedSessionsRetrainIntoANewActiveVersionAndSurviveRestart) {
  TempDir db;
  {
    auto server = ServerWithDictionary(db);
    client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 300});
    // A session without a category is not training data.
    v1::RecordedSession unlabelled = Recorded(rooms_->front());
    EXPECT_EQ(c.UploadSession(unlabelled).status().code(), StatusCode::kInvalidArgument);
    v1::RecordedSession wrong = sensor::ToProto(rooms_->front().session);
    wrong.mutable_start()->set_category("garage");
    auto garage = c.UploadSession(wrong);
    EXPECT_EQ(garage.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(garage.status().message().find("garage"), std::string::npos);
    // One room per category: a training set unlike the one v1 came from
    // (the same set would retrain into identical content, stored as v1).
    // v1 has learned from these sessions, so this retrain is from scratch.
    for (std::size_t i = 0; i < rooms_->size(); i += 2) {
      const auto& room = (*rooms_)[i];
      auto up = c.UploadSession(sensor::ToProto(room.session));
      ASSERT_TRUE(up.ok()) << up.status().ToString();
      EXPECT_EQ(up->session().category(), room.metadata.category());
    }
    // The same session twice is refused; the first copy stays.
    EXPECT_EQ(c.UploadSession(sensor::ToProto(rooms_->front().session)).status().code(),
              StatusCode::kAlreadyExists);

    std::promise<void> running;
    bool first_progress = true;
    v1::RetrainRequest request;
    request.set_activate(true);
    request.set_from_scratch(true);
    auto retrain = std::async(std::launch::async, [&] {
      return c.Retrain(request, [&](const v1::RetrainProgress&) {
        if (first_progress) running.set_value();
        first_progress = false;
      });
    });
    running.get_future().wait();
    auto second = c.Retrain(request);
    EXPECT_EQ(second.status().code(), StatusCode::kAborted) << second.status().ToString();
    auto done = retrain.get();
    ASSERT_TRUE(done.ok()) << done.status().ToString();
    EXPECT_EQ(done->new_version(), "v2");
    EXPECT_DOUBLE_EQ(done->fraction(), 1.0);
    auto info = c.GetDictionary("");
    EXPECT_EQ(info->version(), "v2");
    EXPECT_EQ(info->origin(), "retrain");
    EXPECT_EQ(info->parent_version(), "v1");
    // The new version categorizes.
    EXPECT_TRUE(c.StreamSession(Recorded(rooms_->back())).ok());
  }
  // After a restart every version and training session is still there.
  auto server = RoomcatServer::Start(Options(db / "roomcat.db"));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 60});
  EXPECT_EQ(c.ListDictionaries()->dictionaries_size(), 2);
  EXPECT_EQ(c.ListDictionaries()->active_version(), "v2");
  (*server)->Shutdown();
  (*server)->Wait();
  auto database = storage::OpenRoomcatDatabase(db / "roomcat.db");
  ASSERT_TRUE(database.ok());
  auto sessions = storage::NewSqliteTrainingStore(database->get())->ListSessions();
  ASSERT_TRUE(sessions.ok());
  EXPECT_EQ(sessions->size(), (rooms_->size() + 1) / 2);
}

// Stored content of a dictionary version (defined below).
v1::Dictionary ExportedContent(client::RoomcatClient& c, const std::string& version);

// A from-scratch Retrain on a store that holds no dictionary yet describes
// images as vision.feature_config says (a CNN such as YOLO needs its own
// input size: found through the wire by the incremental service
// experiment); the next from-scratch run on a config without it keeps the
// active version's.
TEST_F(SessionTest, AFromScratchRetrainUsesTheConfiguredCnnPreparationThenKeepsIt) {
  TempDir db;
  const auto cnn = roomcat::testing::WriteTinyCnn(db.path());
  const std::string files = "model_path: \"" + cnn.weights.string() + "\" model_config_path: \"" +
                            cnn.config.string() + "\"";
  const auto options = [&](const std::string& vision) {
    auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 2\n"
                                "laser { tour_length: 80 }\nvision { " + vision + " }\n");
    EXPECT_TRUE(o.ok()) << o.status().ToString();
    o->set_database_path((db / "roomcat.db").string());
    return *o;
  };
  const auto retrain = [](client::RoomcatClient& c) {
    v1::RetrainRequest request;
    request.set_from_scratch(true);
    request.set_activate(true);
    return c.Retrain(request);
  };
  {
    auto server = RoomcatServer::Start(options(
        files + " feature_config { output_layer: \"conv_0\" input_width: 8 input_height: 8 "
                "mean: [0, 0, 0] scale: 0.00392156862745098 swap_rb: true crop_mode: \"single\" "
                "global_average_pool: true }"));
    ASSERT_TRUE(server.ok()) << server.status().ToString();
    client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 300});
    for (std::size_t i = 0; i < rooms_->size(); i += 2) {
      ASSERT_TRUE(c.UploadSession(sensor::ToProto((*rooms_)[i].session)).ok());
    }
    auto done = retrain(c);
    ASSERT_TRUE(done.ok()) << done.status().ToString();
    auto info = c.GetDictionary(done->new_version());
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    const auto& f = info->parameters().feature_config();
    EXPECT_EQ(f.model_file(), "tiny.weights");
    EXPECT_EQ(f.output_layer(), "conv_0");
    EXPECT_EQ(f.input_width(), 8);
    EXPECT_EQ(f.input_height(), 8);
    EXPECT_GT(info->vision_exemplars_per_category_size(), 0);
    // The configured layer has two channels: the exemplars are 2-d.
    const v1::Dictionary content = ExportedContent(c, done->new_version());
    ASSERT_GT(content.vision_exemplars_size(), 0);
    EXPECT_EQ(content.vision_exemplars(0).feature_size(), 2);
  }
  // The same CNN without feature_config (the extractor's default would be
  // 227 x 227): an incremental run describes the new images as the active
  // version's were and keeps its record; so does the next from-scratch run.
  auto server = RoomcatServer::Start(options(files));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 300});
  for (std::size_t i = 1; i < rooms_->size(); i += 2) {
    ASSERT_TRUE(c.UploadSession(sensor::ToProto((*rooms_)[i].session)).ok());
  }
  v1::RetrainRequest incremental;
  incremental.set_activate(true);
  auto grown = c.Retrain(incremental);
  ASSERT_TRUE(grown.ok()) << grown.status().ToString();
  auto grown_info = c.GetDictionary(grown->new_version());
  ASSERT_TRUE(grown_info.ok()) << grown_info.status().ToString();
  EXPECT_EQ(grown_info->parameters().feature_config().input_width(), 8);
  EXPECT_EQ(grown_info->parameters().feature_config().output_layer(), "conv_0");
  const v1::Dictionary grown_content = ExportedContent(c, grown->new_version());
  for (const auto& e : grown_content.vision_exemplars()) EXPECT_EQ(e.feature_size(), 2);
  auto done = retrain(c);
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  auto info = c.GetDictionary(done->new_version());
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->parameters().feature_config().input_width(), 8);
  EXPECT_EQ(info->parameters().feature_config().output_layer(), "conv_0");
}

// Stored content of a dictionary version.
v1::Dictionary ExportedContent(client::RoomcatClient& c, const std::string& version) {
  auto exported = c.ExportDictionary(version);
  EXPECT_TRUE(exported.ok()) << exported.status().ToString();
  v1::Dictionary d;
  EXPECT_TRUE(exported.ok() && d.ParseFromString(exported->second));
  return d;
}

TEST_F(SessionTest, IncrementalRetrainLearnsOnlyNewSessionsOnTopOfTheActiveVersion) {
  TempDir db;
  auto server = ServerWithDictionary(db, &HalfDictionary());
  client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 300});
  for (const auto& room : *rooms_) {
    ASSERT_TRUE(c.UploadSession(sensor::ToProto(room.session)).ok());
  }
  v1::RetrainRequest request;
  request.set_activate(true);
  auto done = c.Retrain(request);
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  EXPECT_EQ(done->new_version(), "v2");
  // v1 learned the even rooms: only the odd half is new.
  EXPECT_NE(done->message().find("incremental on v1: trained on " +
                                 std::to_string(rooms_->size() / 2) + " new sessions"),
            std::string::npos)
      << done->message();
  auto info = c.GetDictionary("v2");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->parent_version(), "v1");
  EXPECT_TRUE(info->active());

  // v2 keeps v1's vocabulary and every v1 laser exemplar (far below the size
  // limit, nothing is compressed), adds the new rooms' exemplars, and lists
  // every session it has learned from.
  const v1::Dictionary before = ExportedContent(c, "v1");
  const v1::Dictionary after = ExportedContent(c, "v2");
  EXPECT_EQ(after.laser_vocabulary(), before.laser_vocabulary());
  std::multiset<std::string> graphs_after;
  for (const auto& e : after.laser_exemplars()) graphs_after.insert(e.graph().SerializeAsString());
  for (const auto& e : before.laser_exemplars()) {
    EXPECT_EQ(graphs_after.count(e.graph().SerializeAsString()), 1u);
  }
  EXPECT_GT(after.laser_exemplars_size(), before.laser_exemplars_size());
  EXPECT_GT(after.vision_exemplars_size(), before.vision_exemplars_size());
  EXPECT_EQ(after.training_sessions_size(), static_cast<int>(rooms_->size()));
  EXPECT_EQ(before.training_sessions_size(), static_cast<int>((rooms_->size() + 1) / 2));
  EXPECT_TRUE(c.StreamSession(Recorded(rooms_->back())).ok());

  // Nothing new to v2: refused, and nothing stored.
  auto again = c.Retrain(request);
  EXPECT_EQ(again.status().code(), StatusCode::kFailedPrecondition) << again.status().ToString();
  EXPECT_NE(again.status().message().find("new to the active dictionary v2"), std::string::npos)
      << again.status().ToString();
  EXPECT_EQ(c.ListDictionaries()->dictionaries_size(), 2);

  // From scratch relearns every stored session, vocabulary included.
  request.set_from_scratch(true);
  auto scratch = c.Retrain(request);
  ASSERT_TRUE(scratch.ok()) << scratch.status().ToString();
  EXPECT_NE(scratch->message().find("trained on " + std::to_string(rooms_->size()) + " sessions"),
            std::string::npos)
      << scratch->message();
  EXPECT_EQ(c.GetDictionary(scratch->new_version())->parent_version(), "v2");
}

TEST_F(SessionTest, AFromScratchRetrainSkipsAStoredSessionWhoseBytesChanged) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 300});
  for (const auto& room : *rooms_) {
    ASSERT_TRUE(c.UploadSession(sensor::ToProto(room.session)).ok());
  }
  // 16 bytes flipped in the middle of one stored session, behind the
  // server's back (a disk or a hand gone wrong).
  std::string damaged;
  {
    auto database = storage::OpenRoomcatDatabase(db / "roomcat.db");
    ASSERT_TRUE(database.ok());
    auto read = (*database)->Prepare(
        "SELECT session_id, recorded FROM training_sessions ORDER BY session_id LIMIT 1");
    ASSERT_TRUE(read.ok() && *(*read)->Step());
    damaged = (*read)->ColumnText(0);
    std::string bytes = (*read)->ColumnBlob(1);
    read->reset();
    ASSERT_GT(bytes.size(), 100u);
    for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 16; ++i) bytes[i] ^= 0x5a;
    auto write =
        (*database)->Prepare("UPDATE training_sessions SET recorded=? WHERE session_id=?");
    ASSERT_TRUE(write.ok());
    ASSERT_TRUE((*write)->BindBlob(1, bytes).ok());
    ASSERT_TRUE((*write)->BindText(2, damaged).ok());
    ASSERT_TRUE((*write)->Run().ok());
  }
  // The stages are the ones training.proto documents for RetrainProgress.
  const std::set<std::string> documented = {
      "load",        "vocabulary",       "lmvg",         "laser dictionary",
      "laser temperature", "laser recall balance", "vision parts", "vision dictionary", "fusion",
      "store"};
  std::vector<std::string> stages;
  v1::RetrainRequest request;
  request.set_from_scratch(true);
  auto done = c.Retrain(request, [&](const v1::RetrainProgress& p) { stages.push_back(p.stage()); });
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  EXPECT_NE(done->message().find("trained on " + std::to_string(rooms_->size() - 1) + " sessions"),
            std::string::npos)
      << "session " << damaged << " must not be learned: " << done->message();
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.front(), "load");
  EXPECT_EQ(stages.back(), "store");
  for (const auto& stage : stages) EXPECT_TRUE(documented.contains(stage)) << stage;
  // The damaged row is kept as it is (for --check-store and the operator).
  auto database = storage::OpenRoomcatDatabase(db / "roomcat.db");
  ASSERT_TRUE(database.ok());
  auto problems = storage::CheckStore(**database);
  ASSERT_TRUE(problems.ok());
  ASSERT_EQ(problems->size(), 1u);
  EXPECT_NE((*problems)[0].find(damaged), std::string::npos) << (*problems)[0];
}

TEST_F(SessionTest, RetrainWithNothingStoredIsAFailedPrecondition) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 60});
  auto r = c.Retrain({});
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition) << r.status().ToString();
  EXPECT_EQ(c.ListDictionaries()->dictionaries_size(), 1);
}

// Uploads every other room, then starts a Retrain (raw stream, so the test
// can cancel it) and waits for its first progress message: the run is going.
struct RunningRetrain {
  RunningRetrain(RoomcatServer& server, const std::vector<sim::DatasetRoom>& rooms)
      : stub(v1::RoomCategorizer::NewStub(server.InProcessChannel())) {
    client::RoomcatClient c(server.InProcessChannel(), {.deadline_s = 300});
    for (std::size_t i = 0; i < rooms.size(); i += 2) {
      EXPECT_TRUE(c.UploadSession(sensor::ToProto(rooms[i].session)).ok());
    }
    v1::RetrainRequest request;
    request.set_from_scratch(true);  // v1 has already learned these sessions
    reader = stub->Retrain(&ctx, request);
    v1::RetrainProgress first;
    started = reader->Read(&first);
  }
  // Drains the stream; its status.
  grpc::Status Finish() {
    v1::RetrainProgress p;
    while (reader->Read(&p)) {
    }
    return reader->Finish();
  }
  std::unique_ptr<v1::RoomCategorizer::Stub> stub;
  grpc::ClientContext ctx;
  std::unique_ptr<grpc::ClientReader<v1::RetrainProgress>> reader;
  bool started = false;
};

TEST_F(SessionTest, ACancelledRetrainStopsAndStoresNothing) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 300});
  RunningRetrain retrain(*server, *rooms_);
  ASSERT_TRUE(retrain.started);
  retrain.ctx.TryCancel();
  EXPECT_EQ(retrain.Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The run stops at its next check and frees the retrainer: a new run is
  // accepted (not ABORTED as "already running") once it has.
  Status again;
  for (int i = 0; i < 600; ++i) {
    v1::RetrainRequest request;
    request.add_categories("no-such-category");  // refused before any training
    again = c.Retrain(request).status();
    if (again.code() != StatusCode::kAborted) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(again.code(), StatusCode::kInvalidArgument) << again.ToString();
  // Nothing was stored by the cancelled run.
  EXPECT_EQ(c.ListDictionaries()->dictionaries_size(), 1);
}

TEST_F(SessionTest, ShutdownStopsARunningRetrainWithoutStoringIt) {
  TempDir db;
  {
    auto server = ServerWithDictionary(db);
    RunningRetrain retrain(*server, *rooms_);
    ASSERT_TRUE(retrain.started);
    server->Shutdown();  // joins the retrain thread: returns only once it stopped
    server->Wait();
    EXPECT_NE(retrain.Finish().error_code(), grpc::StatusCode::OK);
  }
  auto database = storage::OpenRoomcatDatabase(db / "roomcat.db");
  ASSERT_TRUE(database.ok());
  auto versions = storage::NewSqliteDictionaryStore(database->get())->List();
  ASSERT_TRUE(versions.ok());
  EXPECT_EQ(versions->size(), 1u);
}

// The fuzzer's one finding (tests/fuzz/findings/session_stream): `start`,
// 83 empty messages, `end` got no status within 60 s. Over TCP the stream
// ends at once with the first error however many messages follow it (this
// test). Over the in-process channel the same client blocks until its
// deadline: gRPC 1.51's in-process transport completes a client write only
// when the server reads it, and the server stops reading once it has failed
// the stream. That is kept as it is (draining until the client half-closes
// would make TCP clients stream a whole tour before learning of the error);
// in-process clients must read while they write.
TEST_F(SessionTest, ManyMessagesAfterAnErrorStillEndWithItsStatus) {
  TempDir db;
  auto server = ServerWithDictionary(db);
  for (int trailing : {83, 255}) {
    std::vector<v1::SessionRequest> messages{Start()};
    for (int i = 0; i < trailing; ++i) messages.emplace_back();
    messages.push_back(End());
    const grpc::Status s = RawSession(*server, messages, /*over_tcp=*/true);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << trailing;
    EXPECT_NE(s.error_message().find("empty session message"), std::string::npos)
        << s.error_message();
  }
}

}  // namespace
}  // namespace roomcat::server
