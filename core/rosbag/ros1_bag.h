#ifndef ROOMCAT_CORE_ROSBAG_ROS1_BAG_H_
#define ROOMCAT_CORE_ROSBAG_ROS1_BAG_H_

// ROS 1 bags, format 2.0 (wiki.ros.org/Bags/Format/2.0), read and written
// without ROS: records of header fields ("name=value", op = record type) and
// data; messages live in chunks, the index at the end names the chunks and
// connections. The reader walks the index (the bag header's index_pos, then
// the chunk infos' chunk_pos) instead of every record, so an index-data
// record with a wrong length does not throw it off; a bag without an index
// (a recording that did not finish) is read by walking every record.
// Uncompressed chunks only
// (bz2 and lz4 chunks are refused by name). The legacy V1.2 format is
// refused by name. Errors name the byte offset in the file.

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/rosbag/bag.h"

namespace roomcat::rosbag {

class Ros1BagReader : public BagReader {
 public:
  static Result<std::unique_ptr<Ros1BagReader>> Open(const std::filesystem::path& path);

  std::string format() const override { return "ROS 1 bag V2.0"; }
  Dialect dialect() const override { return Dialect::kRos1; }
  const std::vector<BagTopic>& topics() const override { return topics_; }
  Status ForEach(const std::set<std::string>& topics,
                 const std::function<Status(const BagMessage&)>& f) override;

 private:
  Ros1BagReader() = default;
  Status ReadIndex();
  Status ScanUnindexed(size_t first_record);

  std::filesystem::path path_;
  std::string file_;
  std::map<uint32_t, std::string> connection_topic_;
  std::vector<uint64_t> chunk_positions_;
  std::vector<BagTopic> topics_;
};

// True when the file starts like a ROS 1 bag (any version).
bool LooksLikeRos1Bag(const std::filesystem::path& path);

class Ros1BagWriter : public BagWriter {
 public:
  // The file is written by Close(), as one uncompressed chunk.
  static Result<std::unique_ptr<Ros1BagWriter>> Create(const std::filesystem::path& path);

  Dialect dialect() const override { return Dialect::kRos1; }
  Status AddTopic(const std::string& name, const std::string& type) override;
  Status Write(const std::string& topic, int64_t time_ns, std::string_view data) override;
  Status Close() override;

 private:
  explicit Ros1BagWriter(std::filesystem::path path) : path_(std::move(path)) {}
  struct Connection {
    uint32_t id = 0;
    std::string topic, type;
    std::vector<std::pair<int64_t, uint32_t>> index;  // time, offset in the chunk
  };
  std::filesystem::path path_;
  std::map<std::string, Connection> connections_;
  std::string messages_;  // message-data records, in order
  int64_t start_ns_ = -1, end_ns_ = -1;
  bool closed_ = false;
};

}  // namespace roomcat::rosbag

#endif  // ROOMCAT_CORE_ROSBAG_ROS1_BAG_H_
