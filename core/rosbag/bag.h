#ifndef ROOMCAT_CORE_ROSBAG_BAG_H_
#define ROOMCAT_CORE_ROSBAG_BAG_H_

// What the importer and exporter need of a bag, whichever generation:
// topics with their types, and the messages of some topics in time order.
// ROS 1 bags (core/rosbag/ros1_bag.h) are read and written here; rosbag2's
// sqlite3 storage lives in storage/rosbag2.h, since core/ has no SQLite.

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "core/rosbag/wire.h"

namespace roomcat::rosbag {

struct BagTopic {
  std::string name;
  std::string type;  // as the bag spells it
  int64_t messages = 0;
};

struct BagMessage {
  std::string_view topic;
  int64_t time_ns = 0;    // the bag's receive time
  std::string_view data;  // serialized message (valid during the callback)
  int64_t index = 0;      // 0-based index of the message within its topic
};

class BagReader {
 public:
  virtual ~BagReader() = default;
  // "ROS 1 bag V2.0" / "rosbag2 sqlite3".
  virtual std::string format() const = 0;
  virtual Dialect dialect() const = 0;
  virtual const std::vector<BagTopic>& topics() const = 0;
  // Calls `f` for every message of `topics` in receive-time order; stops at
  // the first error, from the bag or from `f`.
  virtual Status ForEach(const std::set<std::string>& topics,
                         const std::function<Status(const BagMessage&)>& f) = 0;
};

class BagWriter {
 public:
  virtual ~BagWriter() = default;
  virtual Dialect dialect() const = 0;
  // Declares a topic; `type` in the dialect's spelling.
  virtual Status AddTopic(const std::string& name, const std::string& type) = 0;
  virtual Status Write(const std::string& topic, int64_t time_ns, std::string_view data) = 0;
  // Completes the file(s); nothing before Close() is a readable bag.
  virtual Status Close() = 0;
};

}  // namespace roomcat::rosbag

#endif  // ROOMCAT_CORE_ROSBAG_BAG_H_
