// RoomcatClient on its own: CancelAll ends calls to a server that never
// answers, without waiting for their deadlines.

#include "client/roomcat_client.h"

#include "client/server_commands.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <future>
#include <string>

#include <gtest/gtest.h>

namespace roomcat::client {
namespace {

// A TCP port that accepts connections (the kernel's backlog) but never says
// a word: a hung server.
class SilentListener {
 public:
  SilentListener() {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(listen(fd_, 16), 0);
    socklen_t n = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n);
    port_ = ntohs(a.sin_port);
  }
  ~SilentListener() { close(fd_); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  int fd_ = -1;
  int port_ = 0;
};

TEST(RoomcatClientTest, CancelAllEndsACallToAHungServerAndEveryLaterOne) {
  SilentListener hung;
  auto client = RoomcatClient::Connect({.address = hung.address(), .deadline_s = 600});
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  auto call = std::async(std::launch::async, [&] { return (*client)->ListDictionaries(); });
  // Whether CancelAll lands before or during the call, the call is cancelled;
  // without it the call would end only by its 600 s deadline.
  (*client)->CancelAll();
  EXPECT_EQ(call.get().status().code(), StatusCode::kCancelled) << call.get().status().ToString();
  EXPECT_EQ((*client)->GetDictionary("v1").status().code(), StatusCode::kCancelled);
}

TEST(RoomcatClientTest, LongCallsCarryNoDeadlineWhenAskedAndShortOnesKeepTheirs) {
  SilentListener hung;
  auto client = RoomcatClient::Connect(
      {.address = hung.address(), .deadline_s = 0.05, .long_call_deadline_s = 0});
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  // A short call ends by its deadline; never connected, that is "unreachable".
  const Status list = (*client)->ListDictionaries().status();
  EXPECT_EQ(list.code(), StatusCode::kUnavailable) << list.ToString();
  EXPECT_NE(list.message().find("cannot reach roomcatd"), std::string::npos) << list.ToString();
  EXPECT_EQ(ExitCodeFor(list), kExitUnreachable);
  // A session is not bound by the short deadline: only cancelling ends it.
  v1::RecordedSession room;
  room.mutable_start()->set_robot_id("r1");
  auto session = std::async(std::launch::async, [&] { return (*client)->StreamSession(room); });
  EXPECT_EQ(session.wait_for(std::chrono::milliseconds(500)), std::future_status::timeout);
  (*client)->CancelAll();
  EXPECT_EQ(session.get().status().code(), StatusCode::kCancelled);
}

TEST(RoomcatClientTest, ADeadlineIsItsOwnExitCodeNotUnreachable) {
  EXPECT_EQ(ExitCodeFor(DeadlineExceededError("Session: deadline passed")), kExitDeadline);
  EXPECT_EQ(ExitCodeFor(UnavailableError("cannot reach roomcatd")), kExitUnreachable);
  EXPECT_NE(kExitDeadline, kExitUnreachable);
}

TEST(RoomcatClientTest, RefusesABadAddressOrDeadline) {
  EXPECT_EQ(RoomcatClient::Connect({.address = "no-port"}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(RoomcatClient::Connect({.address = "127.0.0.1:1", .deadline_s = 0}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      RoomcatClient::Connect({.address = "127.0.0.1:1", .tls_ca_path = "/no/such/ca.pem"})
          .status()
          .code(),
      StatusCode::kNotFound);
}

}  // namespace
}  // namespace roomcat::client
