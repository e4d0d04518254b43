// Fleet follow mode with two servers on loopback TCP: a follower imports and
// activates what its upstream does, survives the upstream restarting,
// notices an upstream gone silent (keepalive) and reports itself behind
// until it has caught up, and forwards labelled sessions upstream exactly
// once.

#include <chrono>
#include <functional>
#include <thread>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "server/server.h"
#include "storage/schema.h"
#include "storage/sha256.h"
#include "storage/training_store.h"
#include "tests/server/metrics_scrape.h"
#include "tests/server/server_testing.h"
#include "tests/server/tcp_blackhole.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

using ::roomcat::servertest::DictionaryBytes;
using ::roomcat::servertest::LabelledSession;
using ::roomcat::servertest::Scrape;
using ::roomcat::servertest::TcpBlackhole;
using ::roomcat::servertest::Value;
using ::roomcat::testing::TempDir;

constexpr char kUpstreamTokens[] =
    "auth { robot_tokens { key: \"replica-1\" value: \"tok-replica\" }\n"
    "       robot_tokens { key: \"robot-a\" value: \"tok-a\" }\n"
    "       relay_robots: \"replica-1\" }\n";

v1::ServerOptions Upstream(const std::filesystem::path& db, int port = 0,
                           const std::string& extra = "") {
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:" + std::to_string(port) +
                              "\"\ncompute_threads: 1\n" + extra);
  EXPECT_TRUE(o.ok()) << o.status().ToString();
  o->set_database_path(db.string());
  return *o;
}

v1::ServerOptions Follower(const std::filesystem::path& db, const std::string& upstream,
                           const std::string& token = "",
                           const std::string& upstream_extra = "") {
  auto o = ParseServerOptions(
      "listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n"
      "upstream { initial_backoff_s: 0.05 max_backoff_s: 0.5 forward_interval_s: 0.2 " +
      upstream_extra + " }\n");
  EXPECT_TRUE(o.ok()) << o.status().ToString();
  o->set_database_path(db.string());
  o->set_upstream_address(upstream);
  o->mutable_upstream()->set_token(token);
  return *o;
}

// Follow mode is asynchronous by nature (a watch stream, a forwarding loop);
// waits for `done` with a generous bound instead of a fixed sleep.
bool Eventually(const std::function<bool()>& done, double seconds = 30) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

client::RoomcatClient ClientOf(RoomcatServer& server, const std::string& token = "") {
  return client::RoomcatClient(server.InProcessChannel(), {.deadline_s = 20, .token = token});
}

std::string ActiveSha(RoomcatServer& server) {
  auto list = ClientOf(server).ListDictionaries();
  if (!list.ok()) return "";
  for (const auto& d : list->dictionaries()) {
    if (d.active()) return d.content_sha256();
  }
  return "";
}

TEST(FollowerTest, ImportsEveryVersionAndActivatesWhatTheUpstreamActivates) {
  TempDir dir;
  auto upstream = RoomcatServer::Start(Upstream(dir / "upstream.db"));
  ASSERT_TRUE(upstream.ok()) << upstream.status().ToString();
  auto up = ClientOf(**upstream);
  const std::string a = DictionaryBytes(6, 1), b = DictionaryBytes(6, 2);
  ASSERT_TRUE(up.ImportDictionary(a, {}).ok());
  ASSERT_TRUE(up.ActivateDictionary("v1").ok());

  auto follower = RoomcatServer::Start(Follower(dir / "follower.db", (*upstream)->address()));
  ASSERT_TRUE(follower.ok()) << follower.status().ToString();
  EXPECT_TRUE(Eventually([&] { return ActiveSha(**follower) == storage::Sha256Hex(a); }))
      << (*follower)->follower()->Stats().last_error;
  auto health = ClientOf(**follower).Health();
  ASSERT_TRUE(health.ok());
  EXPECT_EQ(health->categorizer, grpc::health::v1::HealthCheckResponse::SERVING);

  // A new version arrives before it is activated; activation follows.
  ASSERT_TRUE(up.ImportDictionary(b, {}).ok());
  EXPECT_TRUE(Eventually([&] { return (*follower)->follower()->Stats().imported == 2; }));
  EXPECT_EQ(ActiveSha(**follower), storage::Sha256Hex(a));
  ASSERT_TRUE(up.ActivateDictionary("v2").ok());
  EXPECT_TRUE(Eventually([&] { return ActiveSha(**follower) == storage::Sha256Hex(b); }));
  auto list = ClientOf(**follower).ListDictionaries();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->dictionaries_size(), 2);
  EXPECT_EQ(list->dictionaries(0).origin().rfind("upstream:" + (*upstream)->address(), 0), 0u)
      << list->dictionaries(0).origin();

  // A follower does not train: its versions come from upstream.
  auto retrain = ClientOf(**follower).Retrain({});
  ASSERT_FALSE(retrain.ok());
  EXPECT_EQ(retrain.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(retrain.status().message().find((*upstream)->address()), std::string::npos)
      << retrain.status().ToString();
}

TEST(FollowerTest, SurvivesAnUpstreamRestartAndCatchesUp) {
  TempDir dir;
  auto upstream = RoomcatServer::Start(Upstream(dir / "upstream.db"));
  ASSERT_TRUE(upstream.ok());
  const int port = (*upstream)->port();
  ASSERT_TRUE(ClientOf(**upstream).ImportDictionary(DictionaryBytes(6, 1), {}).ok());
  ASSERT_TRUE(ClientOf(**upstream).ActivateDictionary("v1").ok());
  auto follower = RoomcatServer::Start(Follower(dir / "follower.db", (*upstream)->address()));
  ASSERT_TRUE(follower.ok());
  ASSERT_TRUE(Eventually([&] { return !ActiveSha(**follower).empty(); }));

  // The upstream goes away; the follower keeps serving what it has.
  upstream->reset();
  EXPECT_TRUE(Eventually([&] { return !(*follower)->follower()->Stats().last_error.empty(); }));
  EXPECT_FALSE(ActiveSha(**follower).empty());

  // It comes back on the same port with the same store and a new version.
  auto restarted = RoomcatServer::Start(Upstream(dir / "upstream.db", port));
  ASSERT_TRUE(restarted.ok()) << restarted.status().ToString();
  const std::string b = DictionaryBytes(6, 2);
  ASSERT_TRUE(ClientOf(**restarted).ImportDictionary(b, {}).ok());
  ASSERT_TRUE(ClientOf(**restarted).ActivateDictionary("v2").ok());
  EXPECT_TRUE(Eventually([&] { return ActiveSha(**follower) == storage::Sha256Hex(b); }))
      << (*follower)->follower()->Stats().last_error;
  EXPECT_GE((*follower)->follower()->Stats().connections, 2);
}

std::vector<std::string> StoredSessionIds(const std::filesystem::path& db) {
  auto open = storage::OpenRoomcatDatabase(db);
  EXPECT_TRUE(open.ok()) << open.status().ToString();
  if (!open.ok()) return {};
  auto store = storage::NewSqliteTrainingStore(open->get());
  auto list = store->ListSessions();
  EXPECT_TRUE(list.ok());
  std::vector<std::string> ids;
  for (const auto& s : *list) ids.push_back(s.session_id());
  return ids;
}

TEST(FollowerTest, ForwardsLabelledSessionsUpstreamExactlyOnceWithARelayToken) {
  TempDir dir;
  auto upstream = RoomcatServer::Start(Upstream(dir / "upstream.db", 0, kUpstreamTokens));
  ASSERT_TRUE(upstream.ok()) << upstream.status().ToString();
  // The upstream already has one of the sessions (e.g. the robot uploaded it
  // there itself): forwarding it again is not an error and not a duplicate.
  ASSERT_TRUE(ClientOf(**upstream, "tok-a")
                  .UploadSession(LabelledSession("robot-a", "robot-a-2", "kitchen"))
                  .ok());
  {
    auto follower = RoomcatServer::Start(
        Follower(dir / "follower.db", (*upstream)->address(), "tok-replica"));
    ASSERT_TRUE(follower.ok()) << follower.status().ToString();
    auto local = ClientOf(**follower);
    ASSERT_TRUE(local.UploadSession(LabelledSession("robot-a", "robot-a-1", "bedroom")).ok());
    ASSERT_TRUE(local.UploadSession(LabelledSession("robot-a", "robot-a-2", "kitchen")).ok());
    EXPECT_TRUE(Eventually([&] { return (*follower)->follower()->Stats().forwarded == 2; }))
        << (*follower)->follower()->Stats().last_error;
  }
  EXPECT_EQ(StoredSessionIds(dir / "upstream.db"),
            (std::vector<std::string>{"robot-a-2", "robot-a-1"}));
  // The follower remembers what it forwarded across its own restart.
  auto open = storage::OpenRoomcatDatabase(dir / "follower.db");
  ASSERT_TRUE(open.ok());
  auto pending = storage::NewSqliteTrainingStore(open->get())->LoadUnforwarded(100);
  ASSERT_TRUE(pending.ok());
  EXPECT_TRUE(pending->empty());
}

TEST(FollowerTest, WithoutTheUpstreamTokenNothingIsForwardedAndTheErrorSaysWhy) {
  TempDir dir;
  auto upstream = RoomcatServer::Start(Upstream(dir / "upstream.db", 0, kUpstreamTokens));
  ASSERT_TRUE(upstream.ok());
  auto follower = RoomcatServer::Start(Follower(dir / "follower.db", (*upstream)->address()));
  ASSERT_TRUE(follower.ok());
  ASSERT_TRUE(ClientOf(**follower)
                  .UploadSession(LabelledSession("robot-a", "robot-a-1", "bedroom"))
                  .ok());
  EXPECT_TRUE(Eventually([&] {
    return (*follower)->follower()->Stats().last_error.find("UNAUTHENTICATED") !=
           std::string::npos;
  })) << (*follower)->follower()->Stats().last_error;
  EXPECT_EQ((*follower)->follower()->Stats().forwarded, 0);
  EXPECT_TRUE(StoredSessionIds(dir / "upstream.db").empty());
}

// Pings every 0.2 s, an unanswered one gives up after 0.5 s; the upstream
// must accept that rate.
constexpr char kFastKeepalive[] = "keepalive_s: 0.2 keepalive_timeout_s: 0.5";
constexpr char kAcceptsFastPings[] = "min_ping_interval_s: 0.05\n";

v1::UpstreamStatus UpstreamStatusOf(RoomcatServer& server) {
  auto info = ClientOf(server).GetServerInfo();
  EXPECT_TRUE(info.ok()) << info.status().ToString();
  return info.ok() ? info->upstream() : v1::UpstreamStatus();
}

TEST(FollowerTest, ReportsItselfBehindWhenTheUpstreamGoesSilentAndCatchesUpWhenItReturns) {
  TempDir dir;
  auto upstream = RoomcatServer::Start(Upstream(dir / "upstream.db", 0, kAcceptsFastPings));
  ASSERT_TRUE(upstream.ok()) << upstream.status().ToString();
  const std::string a = DictionaryBytes(6, 1), b = DictionaryBytes(6, 2);
  ASSERT_TRUE(ClientOf(**upstream).ImportDictionary(a, {}).ok());
  ASSERT_TRUE(ClientOf(**upstream).ActivateDictionary("v1").ok());
  TcpBlackhole link((*upstream)->port());
  // max_backoff_s far beyond the test: an unreachable upstream is retried
  // every keepalive_s whatever the backoff grew to while it was cut off.
  auto options = Follower(dir / "follower.db", link.address(), "", kFastKeepalive);
  options.mutable_upstream()->set_max_backoff_s(600);
  options.set_metrics_address("127.0.0.1:0");
  auto follower = RoomcatServer::Start(options);
  ASSERT_TRUE(follower.ok()) << follower.status().ToString();
  auto* f = (*follower)->follower();
  const int metrics = (*follower)->metrics_port();
  ASSERT_TRUE(Eventually([&] { return !f->Stats().behind; })) << f->Stats().last_error;
  EXPECT_EQ(ActiveSha(**follower), storage::Sha256Hex(a));
  std::string text = Scrape(metrics);
  EXPECT_EQ(Value(text, "roomcat_follower_upstream_connected"), 1) << text;
  EXPECT_EQ(Value(text, "roomcat_follower_behind"), 0) << text;
  EXPECT_EQ(Value(text, "roomcat_follower_upstream_contact_age_seconds"), 0) << text;
  EXPECT_TRUE(UpstreamStatusOf(**follower).connected());
  EXPECT_EQ(UpstreamStatusOf(**follower).upstream_active_sha256(), storage::Sha256Hex(a));

  // The link goes silent, no reset: only keepalive can tell the quiet watch
  // stream from a dead one.
  link.Cut();
  EXPECT_TRUE(Eventually([&] { return !f->Stats().connected; }))
      << "the watch never noticed the silent upstream";
  text = Scrape(metrics);
  EXPECT_EQ(Value(text, "roomcat_follower_upstream_connected"), 0) << text;
  EXPECT_EQ(Value(text, "roomcat_follower_behind"), 1) << text;
  EXPECT_GE(Value(text, "roomcat_follower_upstream_contact_age_seconds"), 0) << text;
  const v1::UpstreamStatus cut = UpstreamStatusOf(**follower);
  EXPECT_FALSE(cut.connected());
  EXPECT_TRUE(cut.behind());
  EXPECT_NE(cut.last_error(), "");
  // It keeps serving what it has (by design: docs/spec.md §12).
  EXPECT_EQ(ActiveSha(**follower), storage::Sha256Hex(a));
  auto health = ClientOf(**follower).Health();
  ASSERT_TRUE(health.ok());
  EXPECT_EQ(health->categorizer, grpc::health::v1::HealthCheckResponse::SERVING);

  // The upstream moves on meanwhile; once the link is back the follower
  // reconnects and catches up.
  ASSERT_TRUE(ClientOf(**upstream).ImportDictionary(b, {}).ok());
  ASSERT_TRUE(ClientOf(**upstream).ActivateDictionary("v2").ok());
  EXPECT_TRUE(f->Stats().behind);
  link.Heal();
  EXPECT_TRUE(Eventually([&] { return ActiveSha(**follower) == storage::Sha256Hex(b); }))
      << f->Stats().last_error;
  EXPECT_TRUE(Eventually([&] { return !f->Stats().behind; })) << f->Stats().last_error;
  EXPECT_GE(f->Stats().connections, 2);
  text = Scrape(metrics);
  EXPECT_EQ(Value(text, "roomcat_follower_upstream_connected"), 1) << text;
  EXPECT_EQ(Value(text, "roomcat_follower_behind"), 0) << text;
  EXPECT_EQ(UpstreamStatusOf(**follower).upstream_active_sha256(), storage::Sha256Hex(b));
}

TEST(FollowerTest, IsBehindWhileTheUpstreamIsActiveOnAVersionItHasNotTaken) {
  TempDir dir;
  auto upstream = RoomcatServer::Start(Upstream(dir / "upstream.db"));
  ASSERT_TRUE(upstream.ok());
  // Connected, nothing active anywhere: nothing to catch up on.
  auto follower = RoomcatServer::Start(Follower(dir / "follower.db", (*upstream)->address()));
  ASSERT_TRUE(follower.ok());
  auto* f = (*follower)->follower();
  ASSERT_TRUE(Eventually([&] { return f->Stats().connected; })) << f->Stats().last_error;
  EXPECT_FALSE(f->Stats().behind);
  EXPECT_FALSE(UpstreamStatusOf(**follower).behind());
  // A standalone server has no upstream status at all.
  auto info = ClientOf(**upstream).GetServerInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_FALSE(info->has_upstream());
  // The upstream's active version is the follower's once it has taken it.
  const std::string a = DictionaryBytes(6, 1);
  ASSERT_TRUE(ClientOf(**upstream).ImportDictionary(a, {}).ok());
  ASSERT_TRUE(ClientOf(**upstream).ActivateDictionary("v1").ok());
  EXPECT_TRUE(Eventually([&] { return ActiveSha(**follower) == storage::Sha256Hex(a); }));
  EXPECT_TRUE(Eventually([&] { return !f->Stats().behind; }));
  EXPECT_EQ(f->Stats().upstream_active_sha256, storage::Sha256Hex(a));
}

TEST(FollowerTest, AnUpstreamThatAcceptsItsPingRateKeepsOneWatchStream) {
  TempDir dir;
  // Two upstreams: one accepts pings every 0.05 s, one (min_ping_interval_s
  // 60) takes the follower's 0.2 s pings as abuse and ends its connection.
  auto lenient = RoomcatServer::Start(Upstream(dir / "lenient.db", 0, kAcceptsFastPings));
  auto strict = RoomcatServer::Start(Upstream(dir / "strict.db", 0, "min_ping_interval_s: 60\n"));
  ASSERT_TRUE(lenient.ok() && strict.ok());
  auto kept = RoomcatServer::Start(
      Follower(dir / "kept.db", (*lenient)->address(), "", kFastKeepalive));
  auto refused = RoomcatServer::Start(
      Follower(dir / "refused.db", (*strict)->address(), "", kFastKeepalive));
  ASSERT_TRUE(kept.ok() && refused.ok());
  // The strict upstream's GOAWAYs show the pings are flowing (gRPC doubles
  // the follower's ping interval after each); over the same time the
  // lenient upstream keeps the first stream.
  EXPECT_TRUE(Eventually([&] { return (*refused)->follower()->Stats().connections >= 3; }))
      << (*refused)->follower()->Stats().last_error;
  EXPECT_EQ((*kept)->follower()->Stats().connections, 1)
      << (*kept)->follower()->Stats().last_error;
  EXPECT_TRUE((*kept)->follower()->Stats().connected);
}

}  // namespace
}  // namespace roomcat::server
