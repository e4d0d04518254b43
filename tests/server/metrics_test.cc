// The Prometheus endpoint: scraped over real HTTP, as Prometheus would.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <regex>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "server/server.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

using ::roomcat::testing::TempDir;

v1::ServerOptions MetricsOptions(const TempDir& dir, const std::string& metrics_address) {
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n");
  EXPECT_TRUE(o.ok());
  o->set_database_path((dir / "roomcat.db").string());
  o->set_metrics_address(metrics_address);
  return *o;
}

// GET /metrics from 127.0.0.1:port; the whole response (headers + body).
std::string Scrape(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    ADD_FAILURE() << "cannot connect to the metrics port " << port;
    return "";
  }
  const std::string request = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
  EXPECT_EQ(write(fd, request.data(), request.size()), static_cast<ssize_t>(request.size()));
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = read(fd, buffer, sizeof(buffer))) > 0;) response.append(buffer, n);
  close(fd);
  return response;
}

double Value(const std::string& text, const std::string& series) {
  // "series value" at the start of a line; the series is matched literally.
  const std::string escaped = std::regex_replace(series, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)");
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("(^|\\n)" + escaped + " ([0-9.e+-]+)"))) return -1;
  return std::stod(m[2]);
}

TEST(MetricsTest, CallsAreCountedByMethodAndCodeAndGaugesAreSampled) {
  TempDir dir;
  auto server = RoomcatServer::Start(MetricsOptions(dir, "127.0.0.1:0"));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  ASSERT_GT((*server)->metrics_port(), 0);
  client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 10});
  ASSERT_TRUE(c.ListDictionaries().ok());
  ASSERT_TRUE(c.ListDictionaries().ok());
  EXPECT_FALSE(c.ActivateDictionary("v9").ok());  // NOT_FOUND, counted as such

  const std::string text = Scrape((*server)->metrics_port());
  ASSERT_NE(text.find("200 OK"), std::string::npos) << text;
  EXPECT_EQ(Value(text, "roomcat_rpc_requests_total{code=\"OK\",method=\"/roomcat.v1."
                        "RoomCategorizer/ListDictionaries\"}"),
            2)
      << text;
  EXPECT_EQ(Value(text, "roomcat_rpc_requests_total{code=\"NOT_FOUND\",method=\"/roomcat.v1."
                        "RoomCategorizer/ActivateDictionary\"}"),
            1)
      << text;
  EXPECT_EQ(Value(text, "roomcat_rpc_duration_seconds_count{method=\"/roomcat.v1."
                        "RoomCategorizer/ListDictionaries\"}"),
            2)
      << text;
  EXPECT_EQ(Value(text, "roomcat_compute_threads"), 1) << text;
  EXPECT_EQ(Value(text, "roomcat_active_sessions"), 0) << text;
  EXPECT_EQ(Value(text, "roomcat_compute_queue_depth"), 0) << text;
  // No dictionary is active: no version series at all.
  EXPECT_EQ(text.find("roomcat_dictionary_info{"), std::string::npos) << text;
}

TEST(MetricsTest, ABusyMetricsPortIsRefusedNamingTheAddress) {
  TempDir dir;
  auto first = RoomcatServer::Start(MetricsOptions(dir, "127.0.0.1:0"));
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  TempDir other;
  const std::string taken = "127.0.0.1:" + std::to_string((*first)->metrics_port());
  auto second = RoomcatServer::Start(MetricsOptions(other, taken));
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(second.status().message().find(taken), std::string::npos) << second.status().ToString();
}

TEST(MetricsTest, MetricsAreOffByDefault) {
  TempDir dir;
  auto server = RoomcatServer::Start(MetricsOptions(dir, ""));
  ASSERT_TRUE(server.ok());
  EXPECT_EQ((*server)->metrics_port(), 0);
}

}  // namespace
}  // namespace roomcat::server
