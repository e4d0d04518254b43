#include "storage/dictionary_store.h"

#include <chrono>

#include "core/common/clock.h"
#include "core/common/logging.h"
#include "proto/deterministic.h"
#include "storage/sha256.h"

namespace roomcat::storage {
namespace {

v1::DictionaryInfo DescribeContent(const v1::Dictionary& d, const std::string& bytes,
                                   const std::string& sha) {
  v1::DictionaryInfo info;
  info.set_content_sha256(sha);
  info.set_size_bytes(static_cast<int64_t>(bytes.size()));
  *info.mutable_categories() = d.categories();
  std::vector<int> laser(d.categories_size(), 0), vision(d.categories_size(), 0);
  for (const auto& e : d.laser_exemplars()) ++laser[e.category()];
  for (const auto& e : d.vision_exemplars()) ++vision[e.category()];
  for (int c = 0; c < d.categories_size(); ++c) {
    info.add_laser_exemplars_per_category(laser[c]);
    info.add_vision_exemplars_per_category(vision[c]);
  }
  return info;
}

class SqliteDictionaryStore final : public DictionaryStore {
 public:
  explicit SqliteDictionaryStore(Database* db) : db_(db) {}

  Result<v1::DictionaryInfo> Put(const v1::Dictionary& content,
                                 const PutDictionaryOptions& options) override {
    RC_RETURN_IF_ERROR(ValidateDictionary(content));
    const std::string bytes = SerializeDictionary(content);
    return Store(content, bytes, Sha256Hex(bytes), options);
  }

  Result<v1::DictionaryInfo> PutSerialized(const std::string& bytes,
                                           const std::string& expected_sha256,
                                           const PutDictionaryOptions& options) override {
    const std::string sha = Sha256Hex(bytes);
    if (sha != expected_sha256) {
      return DataLossError("dictionary content sha256 is " + sha + " but " +
                           (expected_sha256.empty() ? std::string("none")
                                                    : expected_sha256) +
                           " was announced: the transfer is corrupt, nothing was stored");
    }
    v1::Dictionary content;
    if (!content.ParseFromString(bytes)) {
      return InvalidArgumentError("dictionary content is not a roomcat.v1.Dictionary");
    }
    RC_RETURN_IF_ERROR(ValidateDictionary(content));
    // Store the canonical bytes so the stored hash is of what we serve.
    const std::string canonical = SerializeDictionary(content);
    return Store(content, canonical, Sha256Hex(canonical), options);
  }

  Result<std::vector<v1::DictionaryInfo>> List() override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(const std::string active, ActiveLocked());
    RC_ASSIGN_OR_RETURN(auto stmt, db_->Prepare("SELECT info FROM dictionaries ORDER BY id"));
    std::vector<v1::DictionaryInfo> out;
    for (;;) {
      RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
      if (!row) break;
      v1::DictionaryInfo info;
      if (!info.ParseFromString(stmt->ColumnBlob(0))) {
        return DataLossError("stored dictionary info is corrupt");
      }
      info.set_active(info.version() == active);
      out.push_back(std::move(info));
    }
    return out;
  }

  Result<v1::DictionaryInfo> GetInfo(const std::string& version) override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(auto stmt, db_->Prepare("SELECT info FROM dictionaries WHERE version=?"));
    RC_RETURN_IF_ERROR(stmt->BindText(1, version));
    RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
    if (!row) return NotFoundError("no dictionary version '" + version + "'");
    v1::DictionaryInfo info;
    if (!info.ParseFromString(stmt->ColumnBlob(0))) {
      return DataLossError("stored info of dictionary " + version + " is corrupt");
    }
    RC_ASSIGN_OR_RETURN(const std::string active, ActiveLocked());
    info.set_active(version == active);
    return info;
  }

  Result<std::string> LoadSerialized(const std::string& version) override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(
        auto stmt, db_->Prepare("SELECT content, content_sha256 FROM dictionaries WHERE version=?"));
    RC_RETURN_IF_ERROR(stmt->BindText(1, version));
    RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
    if (!row) return NotFoundError("no dictionary version '" + version + "'");
    std::string bytes = stmt->ColumnBlob(0);
    if (Sha256Hex(bytes) != stmt->ColumnText(1)) {
      return DataLossError("dictionary " + version +
                           " does not match its stored sha256: the store is corrupt");
    }
    return bytes;
  }

  Result<v1::Dictionary> Load(const std::string& version) override {
    RC_ASSIGN_OR_RETURN(const std::string bytes, LoadSerialized(version));
    v1::Dictionary d;
    if (!d.ParseFromString(bytes)) return DataLossError("dictionary " + version + " is corrupt");
    return d;
  }

  Status Activate(const std::string& version) override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(Transaction tx, db_->BeginImmediate());
    RC_ASSIGN_OR_RETURN(auto exists, db_->Prepare("SELECT 1 FROM dictionaries WHERE version=?"));
    RC_RETURN_IF_ERROR(exists->BindText(1, version));
    RC_ASSIGN_OR_RETURN(const bool row, exists->Step());
    if (!row) return NotFoundError("cannot activate: no dictionary version '" + version + "'");
    exists.reset();
    RC_ASSIGN_OR_RETURN(auto set, db_->Prepare(
                                      "INSERT INTO active_dictionary(singleton, version) "
                                      "VALUES(1, ?) ON CONFLICT(singleton) DO UPDATE SET "
                                      "version=excluded.version"));
    RC_RETURN_IF_ERROR(set->BindText(1, version));
    RC_RETURN_IF_ERROR(set->Run());
    return tx.Commit();
  }

  Result<std::string> ActiveVersion() override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    return ActiveLocked();
  }

 private:
  Result<std::string> ActiveLocked() {
    RC_ASSIGN_OR_RETURN(auto stmt,
                        db_->Prepare("SELECT version FROM active_dictionary WHERE singleton=1"));
    RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
    return row ? stmt->ColumnText(0) : std::string();
  }

  Result<v1::DictionaryInfo> Store(const v1::Dictionary& content, const std::string& bytes,
                                   const std::string& sha, const PutDictionaryOptions& options) {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(Transaction tx, db_->BeginImmediate());
    {
      RC_ASSIGN_OR_RETURN(auto same,
                          db_->Prepare("SELECT info FROM dictionaries WHERE content_sha256=?"));
      RC_RETURN_IF_ERROR(same->BindText(1, sha));
      RC_ASSIGN_OR_RETURN(const bool row, same->Step());
      if (row) {
        v1::DictionaryInfo existing;
        existing.ParseFromString(same->ColumnBlob(0));
        Logger("storage")->info("dictionary content {} is already stored as {}", sha.substr(0, 12),
                                existing.version());
        return existing;
      }
    }
    RC_ASSIGN_OR_RETURN(auto next, db_->Prepare("SELECT COALESCE(MAX(id), 0) + 1 FROM dictionaries"));
    RC_ASSIGN_OR_RETURN(const bool has_next, next->Step());
    if (!has_next) return InternalError("cannot number the new dictionary version");
    const int64_t id = next->ColumnInt(0);
    next.reset();

    v1::DictionaryInfo info = DescribeContent(content, bytes, sha);
    info.set_version("v" + std::to_string(id));
    info.set_created_unix_ms(NowUnixMs());
    info.set_parent_version(options.parent_version);
    info.set_origin(options.origin);

    RC_ASSIGN_OR_RETURN(auto ins, db_->Prepare(
                                      "INSERT INTO dictionaries(id, version, content_sha256, "
                                      "created_unix_ms, parent_version, origin, info, content) "
                                      "VALUES(?, ?, ?, ?, ?, ?, ?, ?)"));
    RC_RETURN_IF_ERROR(ins->BindInt(1, id));
    RC_RETURN_IF_ERROR(ins->BindText(2, info.version()));
    RC_RETURN_IF_ERROR(ins->BindText(3, sha));
    RC_RETURN_IF_ERROR(ins->BindInt(4, info.created_unix_ms()));
    RC_RETURN_IF_ERROR(ins->BindText(5, info.parent_version()));
    RC_RETURN_IF_ERROR(ins->BindText(6, info.origin()));
    RC_RETURN_IF_ERROR(ins->BindBlob(7, info.SerializeAsString()));
    RC_RETURN_IF_ERROR(ins->BindBlob(8, bytes));
    RC_RETURN_IF_ERROR(ins->Run());
    ins.reset();
    RC_RETURN_IF_ERROR(tx.Commit());
    Logger("storage")->info("stored dictionary {} ({} bytes, sha256 {})", info.version(),
                            bytes.size(), sha.substr(0, 12));
    return info;
  }

  Database* db_;
};

}  // namespace

Status ValidateDictionary(const v1::Dictionary& d) {
  if (d.categories_size() == 0) return InvalidArgumentError("dictionary has no categories");
  for (int i = 0; i < d.categories_size(); ++i) {
    if (d.categories(i).name().empty()) {
      return InvalidArgumentError("dictionary category " + std::to_string(i) + " has no name");
    }
    for (int j = 0; j < i; ++j) {
      if (d.categories(j).name() == d.categories(i).name()) {
        return InvalidArgumentError("dictionary lists category '" + d.categories(i).name() +
                                    "' twice");
      }
    }
  }
  for (int i = 0; i < d.laser_exemplars_size(); ++i) {
    const int c = d.laser_exemplars(i).category();
    if (c < 0 || c >= d.categories_size()) {
      return InvalidArgumentError("laser exemplar " + std::to_string(i) + " has category " +
                                  std::to_string(c) + " outside 0.." +
                                  std::to_string(d.categories_size() - 1));
    }
  }
  std::size_t dim = 0;
  for (int i = 0; i < d.vision_exemplars_size(); ++i) {
    const auto& e = d.vision_exemplars(i);
    if (e.category() < 0 || e.category() >= d.categories_size()) {
      return InvalidArgumentError("vision exemplar " + std::to_string(i) + " has category " +
                                  std::to_string(e.category()) + " outside 0.." +
                                  std::to_string(d.categories_size() - 1));
    }
    if (i == 0) dim = static_cast<std::size_t>(e.feature_size());
    if (static_cast<std::size_t>(e.feature_size()) != dim || dim == 0) {
      return InvalidArgumentError("vision exemplar " + std::to_string(i) +
                                  " has a feature of length " +
                                  std::to_string(e.feature_size()) + ", expected " +
                                  std::to_string(dim));
    }
  }
  if (!(d.laser_weight() >= 0 && d.laser_weight() <= 1)) {
    return InvalidArgumentError("dictionary laser_weight must be in [0, 1]");
  }
  return Status::Ok();
}

std::string SerializeDictionary(const v1::Dictionary& d) { return proto::SerializeDeterministic(d); }

std::unique_ptr<DictionaryStore> NewSqliteDictionaryStore(Database* db) {
  return std::make_unique<SqliteDictionaryStore>(db);
}

}  // namespace roomcat::storage
