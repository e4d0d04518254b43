// VisitStreamer without ROS and without a server: what the bridge does with
// messages outside a room, a second start, and a roomcatd that is not there.

#include "client/ros/visit_streamer.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace roomcat::ros_bridge {
namespace {

// A loopback port nothing listens on (bound, then closed): connections are refused.
std::string RefusingAddress() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t n = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  close(fd);
  return "127.0.0.1:" + std::to_string(ntohs(a.sin_port));
}

class Answers {
 public:
  void Add(const VisitAnswer& a) {
    std::lock_guard<std::mutex> lock(mutex_);
    answers_.push_back(a);
    changed_.notify_all();
  }
  // The answers once one is an error that is not retried (bounded wait).
  std::vector<VisitAnswer> UntilGivenUp() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::seconds(60), [&] {
      for (const auto& a : answers_) {
        if (a.state == VisitAnswer::State::kError && !a.retrying) return true;
      }
      return false;
    });
    return answers_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<VisitAnswer> answers_;
};

std::unique_ptr<VisitStreamer> Streamer(Answers* answers, int attempts) {
  auto client = client::RoomcatClient::Connect(
      {.address = RefusingAddress(), .deadline_s = 5, .initial_reconnect_backoff_ms = 50,
       .max_reconnect_backoff_ms = 50});
  EXPECT_TRUE(client.ok());
  StreamerOptions o;
  o.robot_id = "r1";
  o.session_attempts = attempts;
  o.retry_backoff_s = 0.05;
  return std::make_unique<VisitStreamer>(std::move(*client), o,
                                         [answers](const VisitAnswer& a) { answers->Add(a); });
}

v1::LaserScan Scan(double stamp) {
  v1::LaserScan s;
  s.mutable_header()->mutable_stamp()->set_sec(static_cast<int64_t>(stamp));
  s.set_angle_increment(0.1f);
  s.set_angle_max(0.2f);
  s.set_range_max(10.0f);
  for (int i = 0; i < 3; ++i) s.add_ranges(1.0f);
  return s;
}

TEST(VisitStreamerTest, ScansAndImagesWithoutARoomAreCountedAndDropped) {
  Answers answers;
  auto streamer = Streamer(&answers, 1);
  EXPECT_EQ(streamer->AddScan(Scan(1)), VisitStreamer::AddResult::kNoRoom);
  EXPECT_EQ(streamer->AddImage(v1::Image()), VisitStreamer::AddResult::kNoRoom);
  EXPECT_EQ(streamer->AddOdometry(v1::Odometry()), VisitStreamer::AddResult::kNoRoom);
  const StreamerStats s = streamer->Stats();
  EXPECT_EQ(s.dropped_no_room, 2);  // odometry without a room is no loss
  EXPECT_EQ(s.scans_sent, 0);
  EXPECT_FALSE(streamer->EndRoom().ok());
}

TEST(VisitStreamerTest, ASecondStartWhileARoomIsOpenIsRefused) {
  Answers answers;
  auto streamer = Streamer(&answers, 1);
  auto id = streamer->StartRoom("kitchen", "s-1");
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(*id, "s-1");
  auto second = streamer->StartRoom("", "");
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(second.status().message().find("s-1"), std::string::npos);
}

TEST(VisitStreamerTest, AnUnreachableServerIsRetriedThenTheVisitIsGivenUpWithoutACrash) {
  Answers answers;
  auto streamer = Streamer(&answers, 3);
  ASSERT_TRUE(streamer->StartRoom("kitchen", "s-2").ok());
  EXPECT_EQ(streamer->AddScan(Scan(1)), VisitStreamer::AddResult::kQueued);
  const std::vector<VisitAnswer> got = answers.UntilGivenUp();
  std::vector<int> retried, given_up;
  for (const auto& a : got) {
    ASSERT_EQ(a.state, VisitAnswer::State::kError);
    EXPECT_EQ(a.session_id, "s-2");
    EXPECT_EQ(a.label, "kitchen");
    EXPECT_NE(a.error.find("cannot reach roomcatd"), std::string::npos) << a.error;
    (a.retrying ? retried : given_up).push_back(a.attempt);
  }
  EXPECT_EQ(retried, (std::vector<int>{1, 2}));
  EXPECT_EQ(given_up, (std::vector<int>{3}));
  const StreamerStats s = streamer->Stats();
  EXPECT_EQ(s.retries, 2);
  EXPECT_EQ(s.rooms_failed, 1);
  // The given-up visit is closed: later scans are dropped as outside a room.
  EXPECT_FALSE(s.room_open);
  EXPECT_EQ(streamer->AddScan(Scan(2)), VisitStreamer::AddResult::kNoRoom);
  EXPECT_TRUE(streamer->StartRoom("", "s-3").ok());
}

// A camera's 15-30 frames a second would exceed roomcatd's 200 images per
// session within seconds: an image is sent only image_period_s (3 s) of
// stamp time after the last one sent, the others are counted.
TEST(VisitStreamerTest, ImagesCloserThanTheImagePeriodAreThinnedAndCounted) {
  Answers answers;
  auto streamer = Streamer(&answers, 1000);
  ASSERT_TRUE(streamer->StartRoom("kitchen", "s-4").ok());
  for (double stamp : {10.0, 11.0, 12.9, 13.0, 14.0, 16.5, 30.0}) {
    v1::Image image;
    image.mutable_header()->mutable_stamp()->set_sec(static_cast<int64_t>(stamp));
    image.mutable_header()->mutable_stamp()->set_nanosec(
        static_cast<uint32_t>((stamp - static_cast<int64_t>(stamp)) * 1e9));
    EXPECT_EQ(streamer->AddImage(std::move(image)), VisitStreamer::AddResult::kQueued);
  }
  // Sent: 10, 13, 16.5 (3.5 after 13), 30; thinned: 11, 12.9, 14.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (streamer->Stats().images_thinned < 3 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const StreamerStats s = streamer->Stats();
  EXPECT_EQ(s.images_received, 7);
  EXPECT_EQ(s.images_thinned, 3);
}

}  // namespace
}  // namespace roomcat::ros_bridge
