// ROS 1 bags (format 2.0) written and read back; the legacy format, a
// truncated file and a compressed chunk are refused by name.

#include "core/rosbag/ros1_bag.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/rosbag/messages.h"
#include "tests/core/rosbag/bag_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::rosbag {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void WriteAll(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

fs::path WriteBag(const fs::path& path, const testing::Recording& r = {}) {
  auto w = Ros1BagWriter::Create(path);
  EXPECT_TRUE(w.ok());
  EXPECT_TRUE(testing::WriteRecording(**w, r).ok());
  EXPECT_TRUE((*w)->Close().ok());
  return path;
}

TEST(Ros1BagTest, WrittenBagListsItsTopicsAndReplaysMessagesInTimeOrder) {
  roomcat::testing::TempDir dir;
  const fs::path bag = WriteBag(dir / "tiny.bag");
  EXPECT_EQ(ReadAll(bag).substr(0, 13), "#ROSBAG V2.0\n");
  auto r = Ros1BagReader::Open(bag);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::map<std::string, std::pair<std::string, int64_t>> topics;
  for (const auto& t : (*r)->topics()) topics[t.name] = {t.type, t.messages};
  EXPECT_EQ(topics["/scan"], std::make_pair(std::string("sensor_msgs/LaserScan"), int64_t{30}));
  EXPECT_EQ(topics["/odom"].second, 62);
  EXPECT_EQ(topics["/camera/image_raw/compressed"].second, 1);
  int64_t last = -1;
  int scans = 0;
  ASSERT_TRUE((*r)->ForEach({"/scan", "/odom"}, [&](const BagMessage& m) {
                  EXPECT_GE(m.time_ns, last);
                  last = m.time_ns;
                  if (m.topic == "/scan") {
                    EXPECT_EQ(m.index, scans++);
                    auto s = DecodeLaserScan(m.data, Dialect::kRos1);
                    EXPECT_TRUE(s.ok());
                    EXPECT_EQ(s->size(), 361);
                  }
                  return Status::Ok();
                }).ok());
  EXPECT_EQ(scans, 30);
}

// ROS 1 reads bag time 0 as "no time" (`rosbag play` skips such a message),
// and simulated rooms start at stamp 0: such a record is timed 1 ns, its
// message bytes (with their own header stamp) unchanged.
TEST(Ros1BagTest, AMessageAtTimeZeroIsRecordedAtOneNanosecond) {
  roomcat::testing::TempDir dir;
  const fs::path bag = dir / "zero.bag";
  {
    auto w = Ros1BagWriter::Create(bag);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE((*w)->AddTopic("/x", "std_msgs/String").ok());
    ASSERT_TRUE((*w)->Write("/x", 0, "first").ok());
    ASSERT_TRUE((*w)->Write("/x", 5, "second").ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto r = Ros1BagReader::Open(bag);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::vector<std::pair<int64_t, std::string>> seen;
  ASSERT_TRUE((*r)->ForEach({"/x"}, [&](const BagMessage& m) {
                  seen.emplace_back(m.time_ns, std::string(m.data));
                  return Status::Ok();
                }).ok());
  const std::vector<std::pair<int64_t, std::string>> expected = {{1, "first"}, {5, "second"}};
  EXPECT_EQ(seen, expected);
}

TEST(Ros1BagTest, TheLegacyFormatIsRefusedNamingItsVersion) {
  roomcat::testing::TempDir dir;
  WriteAll(dir / "old.bag", std::string("#ROSRECORD V1.2\n") + std::string(64, '\0'));
  auto r = Ros1BagReader::Open(dir / "old.bag");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("format V1.2"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("legacy"), std::string::npos) << r.status().message();
}

TEST(Ros1BagTest, ATruncatedBagNamesTheByteWhereItEnds) {
  roomcat::testing::TempDir dir;
  const std::string bytes = ReadAll(WriteBag(dir / "whole.bag"));
  for (size_t cut : {bytes.size() - 10, bytes.size() / 2, size_t{4200}}) {
    WriteAll(dir / "cut.bag", bytes.substr(0, cut));
    auto r = Ros1BagReader::Open(dir / "cut.bag");
    Status s = r.ok() ? (*r)->ForEach({"/scan"}, [](const BagMessage&) { return Status::Ok(); })
                      : r.status();
    ASSERT_FALSE(s.ok()) << "cut at " << cut;
    EXPECT_EQ(s.code(), StatusCode::kDataLoss) << s.ToString();
    EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("byte"), std::string::npos) << s.message();
  }
}

TEST(Ros1BagTest, ACompressedChunkIsRefusedNamingTheCompression) {
  roomcat::testing::TempDir dir;
  std::string bytes = ReadAll(WriteBag(dir / "whole.bag"));
  const size_t at = bytes.find("compression=none");
  ASSERT_NE(at, std::string::npos);
  // Same length, so every record length stays right.
  bytes.replace(at, 16, "compression=bz2x");
  WriteAll(dir / "bz2.bag", bytes);
  auto r = Ros1BagReader::Open(dir / "bz2.bag");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  Status s = (*r)->ForEach({"/scan"}, [](const BagMessage&) { return Status::Ok(); });
  EXPECT_EQ(s.code(), StatusCode::kUnimplemented) << s.ToString();
  EXPECT_NE(s.message().find("bz2x-compressed"), std::string::npos) << s.message();
}

TEST(Ros1BagTest, ABagWithoutAnIndexIsReadByWalkingItsRecords) {
  roomcat::testing::TempDir dir;
  std::string bytes = ReadAll(WriteBag(dir / "whole.bag"));
  // What a killed `rosbag record` leaves: index_pos 0, nothing after the chunk.
  const size_t field = bytes.find("index_pos=");
  ASSERT_NE(field, std::string::npos);
  bytes.replace(field + 10, 8, std::string(8, '\0'));
  // The chunk follows the magic line and the 4096-byte bag header record.
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return size_t{v};
  };
  const size_t chunk = 13 + 4096;
  const size_t header_len = u32(chunk);
  const size_t chunk_end = chunk + 4 + header_len + 4 + u32(chunk + 4 + header_len);
  WriteAll(dir / "active.bag", bytes.substr(0, chunk_end));
  auto r = Ros1BagReader::Open(dir / "active.bag");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  int scans = 0;
  ASSERT_TRUE((*r)->ForEach({"/scan"}, [&](const BagMessage&) {
                  ++scans;
                  return Status::Ok();
                }).ok());
  EXPECT_EQ(scans, 30);
}

TEST(Ros1BagTest, NotABagIsRefused) {
  roomcat::testing::TempDir dir;
  WriteAll(dir / "x.bag", "hello");
  auto r = Ros1BagReader::Open(dir / "x.bag");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not a ROS 1 bag"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::rosbag
