#include "core/rosbag/ros1_bag.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/rosbag/messages.h"

namespace roomcat::rosbag {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;
// The bag header record is padded to this size so it can be rewritten in place.
constexpr size_t kBagHeaderRecordSize = 4096;

constexpr uint8_t kOpMessageData = 0x02;
constexpr uint8_t kOpBagHeader = 0x03;
constexpr uint8_t kOpIndexData = 0x04;
constexpr uint8_t kOpChunk = 0x05;
constexpr uint8_t kOpChunkInfo = 0x06;
constexpr uint8_t kOpConnection = 0x07;

uint32_t U32At(std::string_view b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
uint64_t U64At(std::string_view b, size_t at) {
  uint64_t v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

struct Record {
  std::map<std::string, std::string_view> fields;
  std::string_view data;
  size_t end = 0;  // offset after the record
};

// Reads the record at `at` of `b`; `base` is b's offset in the file (for
// messages) and `where` names the container.
Result<Record> ReadRecord(std::string_view b, size_t at, size_t base, const std::string& where) {
  auto truncated = [&](size_t need, const char* what) {
    return DataLossError(where + ": truncated at byte " + std::to_string(base + at) + ": " +
                         what + " needs " + std::to_string(need) + " bytes, " +
                         std::to_string(b.size() - std::min(at, b.size())) + " left");
  };
  if (at + 4 > b.size()) return truncated(4, "a record's header length");
  const uint32_t header_len = U32At(b, at);
  if (header_len > b.size() - at - 4) return truncated(header_len, "the record header");
  Record r;
  size_t p = at + 4;
  const size_t header_end = p + header_len;
  while (p < header_end) {
    if (p + 4 > header_end) return truncated(4, "a header field's length");
    const uint32_t n = U32At(b, p);
    p += 4;
    if (n > header_end - p) {
      return DataLossError(where + ": bad record header at byte " + std::to_string(base + at) +
                           ": a field of " + std::to_string(n) + " bytes overruns the header");
    }
    const std::string_view kv = b.substr(p, n);
    const size_t eq = kv.find('=');
    if (eq == std::string_view::npos) {
      return DataLossError(where + ": bad record header at byte " + std::to_string(base + at) +
                           ": a field has no '='");
    }
    r.fields[std::string(kv.substr(0, eq))] = kv.substr(eq + 1);
    p += n;
  }
  if (p + 4 > b.size()) return truncated(4, "a record's data length");
  const uint32_t data_len = U32At(b, p);
  p += 4;
  if (data_len > b.size() - p) return truncated(data_len, "the record data");
  r.data = b.substr(p, data_len);
  r.end = p + data_len;
  return r;
}

Result<std::string_view> Field(const Record& r, const std::string& name, size_t size,
                               const std::string& where) {
  const auto it = r.fields.find(name);
  if (it == r.fields.end() || (size != 0 && it->second.size() != size)) {
    return DataLossError(where + ": record without a valid '" + name + "' field");
  }
  return it->second;
}

Result<uint8_t> Op(const Record& r, const std::string& where) {
  RC_ASSIGN_OR_RETURN(std::string_view op, Field(r, "op", 1, where));
  return static_cast<uint8_t>(op[0]);
}

// "type" from a connection record's data (itself a header of fields).
Result<std::string> ConnectionType(std::string_view data, const std::string& where) {
  size_t p = 0;
  while (p + 4 <= data.size()) {
    const uint32_t n = U32At(data, p);
    p += 4;
    if (n > data.size() - p) break;
    const std::string_view kv = data.substr(p, n);
    if (kv.substr(0, 5) == "type=") return std::string(kv.substr(5));
    p += n;
  }
  return DataLossError(where + ": connection record without a type");
}

int64_t TimeNs(std::string_view t) {
  return static_cast<int64_t>(U32At(t, 0)) * 1000000000 + U32At(t, 4);
}

void PutU32(std::string* out, uint32_t v) { out->append(reinterpret_cast<const char*>(&v), 4); }
void PutField(std::string* out, const std::string& name, std::string_view value) {
  PutU32(out, static_cast<uint32_t>(name.size() + 1 + value.size()));
  out->append(name);
  out->push_back('=');
  out->append(value);
}
std::string U32Bytes(uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }
std::string U64Bytes(uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); }
std::string TimeBytes(int64_t ns) {
  return U32Bytes(static_cast<uint32_t>(ns / 1000000000)) +
         U32Bytes(static_cast<uint32_t>(ns % 1000000000));
}
void PutRecord(std::string* out, const std::string& header, std::string_view data) {
  PutU32(out, static_cast<uint32_t>(header.size()));
  out->append(header);
  PutU32(out, static_cast<uint32_t>(data.size()));
  out->append(data);
}

}  // namespace

bool LooksLikeRos1Bag(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[9] = {};
  in.read(head, 8);
  return std::string_view(head, 8) == "#ROSBAG " || std::string_view(head, 8) == "#ROSRECO";
}

Result<std::unique_ptr<Ros1BagReader>> Ros1BagReader::Open(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path.string() + ": cannot open");
  std::unique_ptr<Ros1BagReader> r(new Ros1BagReader());
  r->path_ = path;
  {
    std::ostringstream ss;
    ss << in.rdbuf();
    r->file_ = ss.str();
  }
  const std::string_view f = r->file_;
  if (f.substr(0, kMagicSize) != kMagic) {
    const size_t eol = f.substr(0, 64).find('\n');
    const std::string first(f.substr(0, eol == std::string_view::npos ? 0 : eol));
    if (first.rfind("#ROSRECORD V1.", 0) == 0 || first.rfind("#ROSBAG V1.", 0) == 0) {
      return FailedPreconditionError(
          path.string() + ": ROS bag format " + first.substr(first.find('V')) + " (\"" + first +
          "\"), a legacy format that is not read; only format 2.0 is (ROS 1's "
          "`rosbag filter IN OUT True` rewrites it as 2.0)");
    }
    return InvalidArgumentError(path.string() + ": not a ROS 1 bag (no \"#ROSBAG V2.0\" line)");
  }
  RC_RETURN_IF_ERROR(r->ReadIndex());
  return r;
}

Status Ros1BagReader::ReadIndex() {
  const std::string where = path_.string();
  const std::string_view f = file_;
  RC_ASSIGN_OR_RETURN(Record header, ReadRecord(f, kMagicSize, 0, where));
  RC_ASSIGN_OR_RETURN(uint8_t op, Op(header, where));
  if (op != kOpBagHeader) {
    return DataLossError(where + ": the first record (byte " + std::to_string(kMagicSize) +
                         ") is not a bag header");
  }
  RC_ASSIGN_OR_RETURN(std::string_view index_pos_field, Field(header, "index_pos", 8, where));
  const uint64_t index_pos = U64At(index_pos_field, 0);
  if (index_pos == 0) return ScanUnindexed(header.end);
  if (index_pos >= f.size()) {
    return DataLossError(where + ": truncated: the index starts at byte " +
                         std::to_string(index_pos) + ", the file has " +
                         std::to_string(f.size()) + " bytes");
  }
  std::map<std::string, int64_t> counts;
  std::map<std::string, std::string> types;
  std::vector<std::pair<uint32_t, uint32_t>> chunk_counts;  // conn, messages
  for (size_t at = index_pos; at < f.size();) {
    RC_ASSIGN_OR_RETURN(Record rec, ReadRecord(f, at, 0, where));
    RC_ASSIGN_OR_RETURN(uint8_t rop, Op(rec, where));
    const std::string here = where + ": record at byte " + std::to_string(at);
    if (rop == kOpConnection) {
      RC_ASSIGN_OR_RETURN(std::string_view conn, Field(rec, "conn", 4, here));
      RC_ASSIGN_OR_RETURN(std::string_view topic, Field(rec, "topic", 0, here));
      RC_ASSIGN_OR_RETURN(std::string type, ConnectionType(rec.data, here));
      connection_topic_[U32At(conn, 0)] = std::string(topic);
      types.emplace(std::string(topic), type);
    } else if (rop == kOpChunkInfo) {
      RC_ASSIGN_OR_RETURN(std::string_view pos, Field(rec, "chunk_pos", 8, here));
      chunk_positions_.push_back(U64At(pos, 0));
      for (size_t p = 0; p + 8 <= rec.data.size(); p += 8) {
        chunk_counts.emplace_back(U32At(rec.data, p), U32At(rec.data, p + 4));
      }
    }
    at = rec.end;
  }
  for (const auto& [conn, n] : chunk_counts) {
    const auto it = connection_topic_.find(conn);
    if (it != connection_topic_.end()) counts[it->second] += n;
  }
  for (const auto& [topic, type] : types) topics_.push_back({topic, type, counts[topic]});
  std::sort(chunk_positions_.begin(), chunk_positions_.end());
  return Status::Ok();
}

// A bag whose recording did not finish (index_pos 0, as `rosbag record`
// leaves a killed .bag.active): its chunks are found by walking every
// record, connections from the chunks' own connection records.
Status Ros1BagReader::ScanUnindexed(size_t first_record) {
  const std::string where = path_.string() + " (unindexed)";
  const std::string_view f = file_;
  std::map<std::string, int64_t> counts;
  std::map<std::string, std::string> types;
  for (size_t at = first_record; at < f.size();) {
    RC_ASSIGN_OR_RETURN(Record rec, ReadRecord(f, at, 0, where));
    RC_ASSIGN_OR_RETURN(uint8_t op, Op(rec, where));
    if (op == kOpChunk) {
      RC_ASSIGN_OR_RETURN(std::string_view compression, Field(rec, "compression", 0, where));
      chunk_positions_.push_back(at);
      const size_t base = rec.end - rec.data.size();
      for (size_t in = 0; compression == "none" && in < rec.data.size();) {
        RC_ASSIGN_OR_RETURN(Record inner, ReadRecord(rec.data, in, base, where));
        RC_ASSIGN_OR_RETURN(uint8_t iop, Op(inner, where));
        RC_ASSIGN_OR_RETURN(std::string_view conn, Field(inner, "conn", 4, where));
        if (iop == kOpConnection) {
          RC_ASSIGN_OR_RETURN(std::string_view topic, Field(inner, "topic", 0, where));
          RC_ASSIGN_OR_RETURN(std::string type, ConnectionType(inner.data, where));
          connection_topic_[U32At(conn, 0)] = std::string(topic);
          types.emplace(std::string(topic), type);
        } else if (iop == kOpMessageData) {
          const auto it = connection_topic_.find(U32At(conn, 0));
          if (it != connection_topic_.end()) ++counts[it->second];
        }
        in = inner.end;
      }
    }
    at = rec.end;
  }
  for (const auto& [topic, type] : types) topics_.push_back({topic, type, counts[topic]});
  return Status::Ok();
}

Status Ros1BagReader::ForEach(const std::set<std::string>& topics,
                              const std::function<Status(const BagMessage&)>& f) {
  struct Pending {
    int64_t time_ns;
    const std::string* topic;
    std::string_view data;
  };
  std::vector<Pending> messages;
  const std::string_view file = file_;
  for (const uint64_t pos : chunk_positions_) {
    const std::string where = path_.string() + ": chunk at byte " + std::to_string(pos);
    if (pos >= file.size()) {
      return DataLossError(path_.string() + ": truncated: a chunk starts at byte " +
                           std::to_string(pos) + ", the file has " +
                           std::to_string(file.size()) + " bytes");
    }
    RC_ASSIGN_OR_RETURN(Record chunk, ReadRecord(file, pos, 0, path_.string()));
    RC_ASSIGN_OR_RETURN(uint8_t op, Op(chunk, where));
    if (op != kOpChunk) return DataLossError(where + ": not a chunk record");
    RC_ASSIGN_OR_RETURN(std::string_view compression, Field(chunk, "compression", 0, where));
    if (compression != "none") {
      return UnimplementedError(where + " is " + std::string(compression) +
                                "-compressed; only uncompressed chunks are read (ROS 1's "
                                "`rosbag decompress` writes an uncompressed copy)");
    }
    const size_t base = static_cast<size_t>(pos) + (chunk.end - pos - chunk.data.size());
    for (size_t at = 0; at < chunk.data.size();) {
      RC_ASSIGN_OR_RETURN(Record rec, ReadRecord(chunk.data, at, base, where));
      RC_ASSIGN_OR_RETURN(uint8_t rop, Op(rec, where));
      if (rop == kOpMessageData) {
        RC_ASSIGN_OR_RETURN(std::string_view conn, Field(rec, "conn", 4, where));
        RC_ASSIGN_OR_RETURN(std::string_view time, Field(rec, "time", 8, where));
        const auto it = connection_topic_.find(U32At(conn, 0));
        if (it == connection_topic_.end()) {
          return DataLossError(where + ": a message at byte " + std::to_string(base + at) +
                               " names connection " + std::to_string(U32At(conn, 0)) +
                               ", which the index does not list");
        }
        if (topics.count(it->second)) messages.push_back({TimeNs(time), &it->second, rec.data});
      }
      at = rec.end;
    }
  }
  std::stable_sort(messages.begin(), messages.end(),
                   [](const Pending& a, const Pending& b) { return a.time_ns < b.time_ns; });
  std::map<std::string_view, int64_t> index;
  for (const auto& m : messages) {
    RC_RETURN_IF_ERROR(f({*m.topic, m.time_ns, m.data, index[*m.topic]++}));
  }
  return Status::Ok();
}

Result<std::unique_ptr<Ros1BagWriter>> Ros1BagWriter::Create(const std::filesystem::path& path) {
  return std::unique_ptr<Ros1BagWriter>(new Ros1BagWriter(path));
}

Status Ros1BagWriter::AddTopic(const std::string& name, const std::string& type) {
  if (connections_.count(name)) return AlreadyExistsError("topic " + name + " added twice");
  Connection c;
  c.id = static_cast<uint32_t>(connections_.size());
  c.topic = name;
  c.type = type;
  connections_.emplace(name, std::move(c));
  return Status::Ok();
}

Status Ros1BagWriter::Write(const std::string& topic, int64_t time_ns, std::string_view data) {
  const auto it = connections_.find(topic);
  if (it == connections_.end()) return FailedPreconditionError("topic " + topic + " not added");
  if (time_ns < 0) return InvalidArgumentError("ROS 1 bags cannot hold negative times");
  // ROS 1 reads time 0 as "no time": `rosbag play` skips such an index entry
  // ("contains invalid time"), and a simulated room starts at stamp 0. The
  // record is timed 1 ns later; the message's own header stamp is untouched.
  time_ns = std::max<int64_t>(time_ns, 1);
  it->second.index.emplace_back(time_ns, static_cast<uint32_t>(messages_.size()));
  std::string header;
  PutField(&header, "conn", U32Bytes(it->second.id));
  PutField(&header, "op", std::string(1, static_cast<char>(kOpMessageData)));
  PutField(&header, "time", TimeBytes(time_ns));
  PutRecord(&messages_, header, data);
  if (start_ns_ < 0 || time_ns < start_ns_) start_ns_ = time_ns;
  end_ns_ = std::max(end_ns_, time_ns);
  return Status::Ok();
}

Status Ros1BagWriter::Close() {
  if (closed_) return Status::Ok();
  closed_ = true;
  auto connection_record = [](const Connection& c) {
    std::string header, data, out;
    PutField(&header, "conn", U32Bytes(c.id));
    PutField(&header, "op", std::string(1, static_cast<char>(kOpConnection)));
    PutField(&header, "topic", c.topic);
    const MessageKind kind = KindOfType(c.type);
    PutField(&data, "topic", c.topic);
    PutField(&data, "type", c.type);
    PutField(&data, "md5sum", Ros1Md5(kind));
    PutField(&data, "message_definition", Ros1Definition(kind));
    PutRecord(&out, header, data);
    return out;
  };
  // The chunk: every connection, then the messages (offsets shift by the
  // connection records' size).
  std::string chunk_data;
  for (const auto& [name, c] : connections_) chunk_data += connection_record(c);
  const auto shift = static_cast<uint32_t>(chunk_data.size());
  chunk_data += messages_;

  std::string out(kMagic, kMagicSize);
  const size_t header_at = out.size();
  out.append(kBagHeaderRecordSize, ' ');  // rewritten below
  const uint64_t chunk_pos = out.size();
  {
    std::string header;
    PutField(&header, "compression", "none");
    PutField(&header, "op", std::string(1, static_cast<char>(kOpChunk)));
    PutField(&header, "size", U32Bytes(static_cast<uint32_t>(chunk_data.size())));
    PutRecord(&out, header, chunk_data);
  }
  for (const auto& [name, c] : connections_) {
    std::string header, data;
    PutField(&header, "conn", U32Bytes(c.id));
    PutField(&header, "count", U32Bytes(static_cast<uint32_t>(c.index.size())));
    PutField(&header, "op", std::string(1, static_cast<char>(kOpIndexData)));
    PutField(&header, "ver", U32Bytes(1));
    for (const auto& [t, offset] : c.index) data += TimeBytes(t) + U32Bytes(offset + shift);
    PutRecord(&out, header, data);
  }
  const uint64_t index_pos = out.size();
  for (const auto& [name, c] : connections_) out += connection_record(c);
  {
    std::string header, data;
    PutField(&header, "chunk_pos", U64Bytes(chunk_pos));
    PutField(&header, "count", U32Bytes(static_cast<uint32_t>(connections_.size())));
    PutField(&header, "end_time", TimeBytes(std::max<int64_t>(end_ns_, 0)));
    PutField(&header, "op", std::string(1, static_cast<char>(kOpChunkInfo)));
    PutField(&header, "start_time", TimeBytes(std::max<int64_t>(start_ns_, 0)));
    PutField(&header, "ver", U32Bytes(1));
    for (const auto& [name, c] : connections_) {
      data += U32Bytes(c.id) + U32Bytes(static_cast<uint32_t>(c.index.size()));
    }
    PutRecord(&out, header, data);
  }
  {
    std::string header, record;
    PutField(&header, "chunk_count", U32Bytes(1));
    PutField(&header, "conn_count", U32Bytes(static_cast<uint32_t>(connections_.size())));
    PutField(&header, "index_pos", U64Bytes(index_pos));
    PutField(&header, "op", std::string(1, static_cast<char>(kOpBagHeader)));
    const size_t padding = kBagHeaderRecordSize - 8 - header.size();
    PutRecord(&record, header, std::string(padding, ' '));
    out.replace(header_at, kBagHeaderRecordSize, record);
  }
  std::ofstream file(path_, std::ios::binary | std::ios::trunc);
  if (!file) return NotFoundError(path_.string() + ": cannot create");
  file.write(out.data(), static_cast<std::streamsize>(out.size()));
  file.close();
  if (!file) return InternalError(path_.string() + ": write failed");
  return Status::Ok();
}

}  // namespace roomcat::rosbag
