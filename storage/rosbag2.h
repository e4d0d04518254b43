#ifndef ROOMCAT_STORAGE_ROSBAG2_H_
#define ROOMCAT_STORAGE_ROSBAG2_H_

// ROS 2 bags in rosbag2's sqlite3 storage: a folder with metadata.yaml and
// one or more .db3 files (tables `topics` and `messages`, CDR payloads).
// Here rather than in core/rosbag because core/ has no SQLite; the bag
// interfaces and the CDR decoding are core/rosbag's.

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/rosbag/bag.h"
#include "storage/sqlite.h"

namespace roomcat::storage {

class Rosbag2Reader : public rosbag::BagReader {
 public:
  // `path`: the bag folder (metadata.yaml names its .db3 files; without it,
  // every .db3 in the folder) or one .db3 file. Compressed bags and
  // serializations other than CDR are refused by name; a .db3 shorter than
  // its header says is DATA_LOSS naming the byte where it ends.
  static Result<std::unique_ptr<Rosbag2Reader>> Open(const std::filesystem::path& path);

  std::string format() const override { return "rosbag2 sqlite3"; }
  rosbag::Dialect dialect() const override { return rosbag::Dialect::kCdr; }
  const std::vector<rosbag::BagTopic>& topics() const override { return topics_; }
  Status ForEach(const std::set<std::string>& topics,
                 const std::function<Status(const rosbag::BagMessage&)>& f) override;

 private:
  Rosbag2Reader() = default;
  std::vector<std::unique_ptr<Database>> files_;
  std::vector<std::filesystem::path> paths_;
  std::vector<rosbag::BagTopic> topics_;
  std::map<std::string, std::string> serialization_;  // topic -> format
};

// True when `path` is a folder with metadata.yaml or a .db3 file.
bool LooksLikeRosbag2(const std::filesystem::path& path);

class Rosbag2Writer : public rosbag::BagWriter {
 public:
  // Creates the folder `dir` (which must not exist) with <name>_0.db3
  // (name: the folder's name when empty); metadata.yaml is written by Close().
  static Result<std::unique_ptr<Rosbag2Writer>> Create(const std::filesystem::path& dir,
                                                       const std::string& name = "");

  rosbag::Dialect dialect() const override { return rosbag::Dialect::kCdr; }
  Status AddTopic(const std::string& name, const std::string& type) override;
  Status Write(const std::string& topic, int64_t time_ns, std::string_view data) override;
  Status Close() override;

 private:
  Rosbag2Writer() = default;
  std::filesystem::path dir_, db_path_;
  std::unique_ptr<Database> db_;
  std::unique_ptr<Transaction> txn_;
  struct Topic {
    int64_t id = 0;
    std::string type;
    int64_t messages = 0;
  };
  std::map<std::string, Topic> topics_;
  int64_t start_ns_ = -1, end_ns_ = -1, messages_ = 0;
  bool closed_ = false;
};

}  // namespace roomcat::storage

#endif  // ROOMCAT_STORAGE_ROSBAG2_H_
