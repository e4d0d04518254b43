#include "storage/rosbag2.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace roomcat::storage {
namespace {

namespace fs = std::filesystem;

constexpr char kMetadataFile[] = "metadata.yaml";
constexpr size_t kSqliteHeaderBytes = 100;

std::string Trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\"'");
  const auto e = s.find_last_not_of(" \t\r\"'");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// What the reader needs of metadata.yaml: the .db3 files and the
// compression. The file is rosbag2's own fixed layout, so a line scan does.
struct Metadata {
  std::vector<std::string> files;
  std::string compression;
};

Result<Metadata> ReadMetadata(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path.string() + ": cannot open");
  Metadata m;
  std::string line;
  bool in_files = false;
  while (std::getline(in, line)) {
    const std::string t = Trim(line);
    if (t.rfind("relative_file_paths:", 0) == 0) {
      in_files = true;
      continue;
    }
    if (in_files && t.rfind("- ", 0) == 0) {
      m.files.push_back(Trim(t.substr(2)));
      continue;
    }
    in_files = false;
    if (t.rfind("compression_format:", 0) == 0) m.compression = Trim(t.substr(19));
  }
  return m;
}

uint32_t BigEndian(const unsigned char* p, int n) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

// A truncated .db3 opens and fails later with "malformed"; its header says
// how long it should be.
Status CheckLength(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[kSqliteHeaderBytes] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const auto got = static_cast<size_t>(in.gcount());
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (got < sizeof h || std::string_view(reinterpret_cast<char*>(h), 15) != "SQLite format 3") {
    return DataLossError(path.string() + ": not an SQLite database (" + std::to_string(size) +
                         " bytes, no SQLite header)");
  }
  uint32_t page = BigEndian(h + 16, 2);
  if (page == 1) page = 65536;
  const uint32_t pages = BigEndian(h + 28, 4);
  const bool header_size_valid = BigEndian(h + 24, 4) == BigEndian(h + 92, 4);
  const uint64_t expected = static_cast<uint64_t>(page) * pages;
  if (header_size_valid && pages > 0 && size < expected) {
    return DataLossError(path.string() + ": truncated: the file ends at byte " +
                         std::to_string(size) + ", its header says " + std::to_string(pages) +
                         " pages of " + std::to_string(page) + " bytes (" +
                         std::to_string(expected) + ")");
  }
  return Status::Ok();
}

}  // namespace

bool LooksLikeRosbag2(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return fs::exists(path / kMetadataFile, ec);
  return path.extension() == ".db3";
}

Result<std::unique_ptr<Rosbag2Reader>> Rosbag2Reader::Open(const fs::path& path) {
  std::unique_ptr<Rosbag2Reader> r(new Rosbag2Reader());
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const fs::path meta = path / kMetadataFile;
    if (fs::exists(meta, ec)) {
      RC_ASSIGN_OR_RETURN(Metadata m, ReadMetadata(meta));
      if (!m.compression.empty()) {
        return UnimplementedError(meta.string() + ": the bag is " + m.compression +
                                  "-compressed; only uncompressed bags are read (`ros2 bag "
                                  "convert` writes an uncompressed copy)");
      }
      for (const auto& f : m.files) r->paths_.push_back(path / f);
    }
    if (r->paths_.empty()) {
      for (const auto& e : fs::directory_iterator(path, ec)) {
        if (e.path().extension() == ".db3") r->paths_.push_back(e.path());
      }
      std::sort(r->paths_.begin(), r->paths_.end());
    }
    if (r->paths_.empty()) {
      return NotFoundError(path.string() + ": no .db3 file (not a rosbag2 sqlite3 bag)");
    }
  } else {
    r->paths_.push_back(path);
  }
  std::map<std::string, rosbag::BagTopic> topics;
  for (const auto& p : r->paths_) {
    if (!fs::exists(p, ec)) return NotFoundError(p.string() + ": missing (named by the bag)");
    RC_RETURN_IF_ERROR(CheckLength(p));
    DatabaseOptions o;
    o.read_only = true;
    o.create_if_missing = false;
    o.wal = false;
    RC_ASSIGN_OR_RETURN(auto db, Database::Open(p, o));
    auto q = db->Prepare(
        "SELECT t.name, t.type, t.serialization_format, "
        "(SELECT count(*) FROM messages m WHERE m.topic_id = t.id) FROM topics t");
    if (!q.ok()) {
      return q.status().WithContext(p.string() + ": not a rosbag2 database (no topics table?)");
    }
    for (;;) {
      RC_ASSIGN_OR_RETURN(bool row, (*q)->Step());
      if (!row) break;
      rosbag::BagTopic& t = topics[(*q)->ColumnText(0)];
      t.name = (*q)->ColumnText(0);
      t.type = (*q)->ColumnText(1);
      t.messages += (*q)->ColumnInt(3);
      r->serialization_[t.name] = (*q)->ColumnText(2);
    }
    q->reset();
    r->files_.push_back(std::move(db));
  }
  for (auto& [name, t] : topics) r->topics_.push_back(std::move(t));
  return r;
}

Status Rosbag2Reader::ForEach(const std::set<std::string>& topics,
                              const std::function<Status(const rosbag::BagMessage&)>& f) {
  for (const auto& t : topics) {
    const auto it = serialization_.find(t);
    if (it != serialization_.end() && it->second != "cdr") {
      return UnimplementedError("topic " + t + " is serialized as \"" + it->second +
                                "\"; only cdr is read");
    }
  }
  std::map<std::string, int64_t> index;
  for (size_t i = 0; i < files_.size(); ++i) {
    auto& db = *files_[i];
    RC_ASSIGN_OR_RETURN(auto ids, db.Prepare("SELECT id, name FROM topics"));
    std::map<int64_t, std::string> wanted;
    for (;;) {
      RC_ASSIGN_OR_RETURN(bool row, ids->Step());
      if (!row) break;
      if (topics.count(ids->ColumnText(1))) wanted[ids->ColumnInt(0)] = ids->ColumnText(1);
    }
    ids.reset();
    if (wanted.empty()) continue;
    // Only the wanted topics' rows are read (a camera topic's blobs are not).
    std::string ids_sql;
    for (const auto& [id, name] : wanted) {
      ids_sql += (ids_sql.empty() ? "" : ",") + std::to_string(id);
    }
    RC_ASSIGN_OR_RETURN(auto q, db.Prepare("SELECT topic_id, timestamp, data FROM messages WHERE "
                                           "topic_id IN (" + ids_sql +
                                           ") ORDER BY timestamp, id"));
    for (;;) {
      auto row = q->Step();
      if (!row.ok()) return row.status().WithContext(paths_[i].string());
      if (!*row) break;
      const auto it = wanted.find(q->ColumnInt(0));
      if (it == wanted.end()) continue;
      const std::string data = q->ColumnBlob(2);
      RC_RETURN_IF_ERROR(f({it->second, q->ColumnInt(1), data, index[it->second]++}));
    }
  }
  return Status::Ok();
}

Result<std::unique_ptr<Rosbag2Writer>> Rosbag2Writer::Create(const fs::path& dir,
                                                             const std::string& name) {
  std::error_code ec;
  if (fs::exists(dir, ec)) return AlreadyExistsError(dir.string() + " exists");
  if (!fs::create_directories(dir, ec)) {
    return InternalError(dir.string() + ": cannot create: " + ec.message());
  }
  std::unique_ptr<Rosbag2Writer> w(new Rosbag2Writer());
  w->dir_ = dir;
  const std::string stem =
      !name.empty() ? name
                    : (dir.filename().empty() ? dir.parent_path() : dir).filename().string();
  w->db_path_ = dir / (stem + "_0.db3");
  DatabaseOptions o;
  o.wal = false;
  RC_ASSIGN_OR_RETURN(w->db_, Database::Open(w->db_path_, o));
  RC_RETURN_IF_ERROR(w->db_->Execute(
      "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
      "INSERT INTO schema VALUES (3, 'humble');"
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
      "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
      "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
      "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"));
  RC_ASSIGN_OR_RETURN(Transaction t, w->db_->BeginImmediate());
  w->txn_ = std::make_unique<Transaction>(std::move(t));
  return w;
}

Status Rosbag2Writer::AddTopic(const std::string& name, const std::string& type) {
  if (topics_.count(name)) return AlreadyExistsError("topic " + name + " added twice");
  RC_ASSIGN_OR_RETURN(auto q, db_->Prepare("INSERT INTO topics(name, type, serialization_format, "
                                           "offered_qos_profiles) VALUES (?, ?, 'cdr', '')"));
  RC_RETURN_IF_ERROR(q->BindText(1, name));
  RC_RETURN_IF_ERROR(q->BindText(2, type));
  RC_RETURN_IF_ERROR(q->Run());
  topics_[name] = {db_->LastInsertRowId(), type, 0};
  return Status::Ok();
}

Status Rosbag2Writer::Write(const std::string& topic, int64_t time_ns, std::string_view data) {
  const auto it = topics_.find(topic);
  if (it == topics_.end()) return FailedPreconditionError("topic " + topic + " not added");
  RC_ASSIGN_OR_RETURN(
      auto q, db_->Prepare("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)"));
  RC_RETURN_IF_ERROR(q->BindInt(1, it->second.id));
  RC_RETURN_IF_ERROR(q->BindInt(2, time_ns));
  RC_RETURN_IF_ERROR(q->BindBlob(3, data));
  RC_RETURN_IF_ERROR(q->Run());
  ++it->second.messages;
  ++messages_;
  if (start_ns_ < 0 || time_ns < start_ns_) start_ns_ = time_ns;
  end_ns_ = std::max(end_ns_, time_ns);
  return Status::Ok();
}

Status Rosbag2Writer::Close() {
  if (closed_) return Status::Ok();
  closed_ = true;
  RC_RETURN_IF_ERROR(txn_->Commit());
  txn_.reset();
  db_.reset();
  const int64_t start = std::max<int64_t>(start_ns_, 0);
  const int64_t duration = std::max<int64_t>(end_ns_ - start_ns_, 0);
  std::ostringstream y;
  y << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
    << "  duration:\n    nanoseconds: " << duration << "\n"
    << "  starting_time:\n    nanoseconds_since_epoch: " << start << "\n"
    << "  message_count: " << messages_ << "\n  topics_with_message_count:\n";
  for (const auto& [name, t] : topics_) {
    y << "    - topic_metadata:\n        name: " << name << "\n        type: " << t.type
      << "\n        serialization_format: cdr\n        offered_qos_profiles: \"\"\n"
      << "      message_count: " << t.messages << "\n";
  }
  const std::string db = db_path_.filename().string();
  y << "  compression_format: \"\"\n  compression_mode: \"\"\n"
    << "  relative_file_paths:\n    - " << db << "\n  files:\n    - path: " << db << "\n"
    << "      starting_time:\n        nanoseconds_since_epoch: " << start << "\n"
    << "      duration:\n        nanoseconds: " << duration << "\n"
    << "      message_count: " << messages_ << "\n";
  std::ofstream out(dir_ / kMetadataFile, std::ios::trunc);
  out << y.str();
  out.close();
  if (!out) return InternalError((dir_ / kMetadataFile).string() + ": write failed");
  return Status::Ok();
}

}  // namespace roomcat::storage
