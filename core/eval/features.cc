#include "core/eval/features.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include "core/common/logging.h"
#include "core/eval/psi_cache.h"
#include "core/laser/scan_view.h"
#include "core/laser/vocabulary_proto.h"
#include "core/lmvg/lmvg_proto.h"
#include "core/sim/dataset.h"
#include "core/vision/sensor_image_adapter.h"
#include "core/vision/vision_proto.h"

namespace roomcat::eval {
namespace {

constexpr char kLaserMagic[8] = {'R', 'C', 'L', 'M', 'V', 'G', '\0', '\1'};
constexpr char kVisionMagic[8] = {'R', 'C', 'V', 'I', 'S', '\0', '\0', '\1'};
constexpr uint32_t kEndMark = 0x454e4421;  // "END!"

// A little-endian byte writer / reader for the cache files.
class Writer {
 public:
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>(v >> (8 * i)));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<char>(v >> (8 * i)));
  }
  void Bytes(const std::string& s) {
    U32(static_cast<uint32_t>(s.size()));
    out_ += s;
  }
  void Raw(const void* p, size_t n) {
    out_.append(static_cast<const char*>(p), n);
  }
  const std::string& data() const { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string data) : data_(std::move(data)) {}
  bool U32(uint32_t* v) {
    if (pos_ + 4 > data_.size()) return false;
    *v = 0;
    for (int i = 0; i < 4; ++i)
      *v |= static_cast<uint32_t>(static_cast<unsigned char>(data_[pos_ + i]))
            << (8 * i);
    pos_ += 4;
    return true;
  }
  bool U64(uint64_t* v) {
    uint32_t lo, hi;
    if (!U32(&lo) || !U32(&hi)) return false;
    *v = lo | (static_cast<uint64_t>(hi) << 32);
    return true;
  }
  bool Bytes(std::string* s) {
    uint32_t n;
    if (!U32(&n) || pos_ + n > data_.size()) return false;
    s->assign(data_, pos_, n);
    pos_ += n;
    return true;
  }
  bool Raw(void* p, size_t n) {
    if (pos_ + n > data_.size()) return false;
    std::memcpy(p, data_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool Magic(const char (&m)[8]) {
    char got[8];
    return Raw(got, 8) && std::memcmp(got, m, 8) == 0;
  }

 private:
  std::string data_;
  size_t pos_ = 0;
};

Status WriteAtomically(const std::filesystem::path& path,
                       const std::string& bytes) {
  if (!path.parent_path().empty())
    std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return InternalError("cannot write " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    return InternalError("cannot rename " + tmp.string() + ": " + ec.message());
  return Status::Ok();
}

// The file's bytes, or nullopt when absent.
std::optional<std::string> ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What a cache was computed from: every room's id and the bytes of every
// file in its folder (scans, odometry, images, metadata), so that a dataset
// rebuilt with the same room ids but other data never reuses a cache
// (issue 31). FNV-1a over the contents, streamed.
std::string RoomsKey(const std::vector<std::filesystem::path>& room_dirs) {
  std::string key;
  std::vector<char> buffer(1 << 16);
  for (const auto& d : room_dirs) {
    key += d.filename().string() + "{";
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    for (auto it = std::filesystem::recursive_directory_iterator(d, ec);
         !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
      if (it->is_regular_file()) files.push_back(it->path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      uint64_t h = 1469598103934665603ull;
      std::ifstream in(f, std::ios::binary);
      while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        for (std::streamsize i = 0; i < in.gcount(); ++i) {
          h ^= static_cast<unsigned char>(buffer[static_cast<std::size_t>(i)]);
          h *= 1099511628211ull;
        }
      }
      key += std::filesystem::relative(f, d).string() + "=" + std::to_string(h) + ";";
    }
    key += "}";
  }
  return key;
}

Result<LaserFeatures> ParseLaser(std::string bytes, uint64_t fingerprint,
                                 size_t rooms) {
  Reader in(std::move(bytes));
  uint64_t fp;
  if (!in.Magic(kLaserMagic) || !in.U64(&fp))
    return DataLossError("bad header");
  if (fp != fingerprint)
    return FailedPreconditionError("made from other rooms or options");
  LaserFeatures f;
  std::string vocab;
  if (!in.Bytes(&vocab)) return DataLossError("truncated vocabulary");
  v1::PartVocabulary vp;
  if (!vp.ParseFromString(vocab)) return DataLossError("corrupt vocabulary");
  RC_ASSIGN_OR_RETURN(f.vocabulary, laser::FromProto(vp));
  uint32_t n;
  if (!in.U32(&n) || n != rooms) return DataLossError("room count mismatch");
  f.rooms.resize(n);
  for (uint32_t r = 0; r < n; ++r) {
    uint32_t g;
    if (!in.U32(&g)) return DataLossError("truncated");
    for (uint32_t i = 0; i < g; ++i) {
      std::string s;
      v1::Lmvg p;
      if (!in.Bytes(&s) || !p.ParseFromString(s))
        return DataLossError("corrupt LMVG");
      RC_ASSIGN_OR_RETURN(lmvg::Graph graph, lmvg::FromProto(p));
      f.rooms[r].push_back(std::move(graph));
    }
  }
  uint32_t end;
  if (!in.U32(&end) || end != kEndMark)
    return DataLossError("truncated (no end mark)");
  return f;
}

Result<VisionFeatures> ParseVision(std::string bytes, uint64_t fingerprint,
                                   size_t rooms) {
  Reader in(std::move(bytes));
  uint64_t fp;
  if (!in.Magic(kVisionMagic) || !in.U64(&fp))
    return DataLossError("bad header");
  if (fp != fingerprint)
    return FailedPreconditionError("made from other rooms or options");
  VisionFeatures f;
  uint32_t n;
  if (!in.Bytes(&f.extractor) || !in.U32(&n) || n != rooms)
    return DataLossError("bad header");
  f.rooms.resize(n);
  for (uint32_t r = 0; r < n; ++r) {
    uint32_t images;
    if (!in.U32(&images)) return DataLossError("truncated");
    for (uint32_t i = 0; i < images; ++i) {
      uint32_t rows, cols;
      if (!in.U32(&rows) || !in.U32(&cols)) return DataLossError("truncated");
      vision::FeatureMatrix m(rows, cols);
      if (!in.Raw(m.data(), sizeof(float) * rows * cols))
        return DataLossError("truncated");
      f.rooms[r].push_back(std::move(m));
    }
  }
  uint32_t end;
  if (!in.U32(&end) || end != kEndMark)
    return DataLossError("truncated (no end mark)");
  return f;
}

}  // namespace

Status LaserFeatureOptions::Validate() const {
  RC_RETURN_IF_ERROR(pipeline.Validate());
  RC_RETURN_IF_ERROR(vocabulary.Validate());
  if (vocabulary_scan_stride < 1) {
    return InvalidArgumentError("laser.vocabulary_scan_stride must be >= 1");
  }
  return Status::Ok();
}

std::string LaserFeatureOptions::Describe() const {
  std::ostringstream s;
  s.precision(17);
  // v2: tours end where the robot's path does (laser::TourCutter).
  // v3: layer 1 bridges lost beams and resamples other lasers (docs/spec.md
  // §4.1, §4.2); its options are part of the key.
  const laser::Layer1Options& l1 = vocabulary.layer1;
  s << "laser-v3 scans_per_map=" << pipeline.local_map.scans_per_map
    << " path_break_gap_s=" << pipeline.path_break_gap_s
    << " node_keep_fraction=" << pipeline.lmvg.node_keep_fraction
    << " min_tour_scans=" << pipeline.min_tour_scans
    << " min_parts=" << pipeline.min_parts
    << " layer2=" << vocabulary.layer2_types
    << " layer3=" << vocabulary.layer3_types
    << " layer3_stride=" << vocabulary.layer3_stride
    << " stride=" << vocabulary_scan_stride << " l1_jump=" << l1.chain_break_jump
    << " l1_fragment=" << l1.fragment_length << " l1_support=" << l1.fit_support
    << " l1_min_points=" << l1.min_points_per_fragment << " l1_bins=" << l1.orientation_bins
    << " l1_gap=" << l1.max_gap_beams << " l1_resample=" << l1.resample
    << " l1_beams=" << l1.canonical_beams << " l1_step=" << l1.canonical_angle_increment
    << " l1_range=" << l1.canonical_range_max;
  return s.str();
}

Status VisionFeatureOptions::Validate() const {
  RC_RETURN_IF_ERROR(pipeline.Validate());
  RC_RETURN_IF_ERROR(features.Validate());
  if (max_images_per_room < 1) {
    return InvalidArgumentError("vision.max_images_per_room must be >= 1");
  }
  return Status::Ok();
}

std::string VisionFeatureOptions::Describe() const {
  return "vision-v1 " + vision::ToProto(pipeline, features).ShortDebugString() +
         " max_images=" + std::to_string(max_images_per_room);
}

Result<LaserFeatures> LoadOrBuildLaserFeatures(
    const std::vector<std::filesystem::path>& room_dirs,
    const LaserFeatureOptions& options, const std::filesystem::path& cache_file,
    ThreadPool* pool, const StageProgress& progress) {
  RC_RETURN_IF_ERROR(options.Validate());
  auto log = Logger("core");
  const uint64_t fingerprint =
      Fingerprint(options.Describe() + "|" + RoomsKey(room_dirs));
  if (!cache_file.empty()) {
    if (auto bytes = ReadAll(cache_file)) {
      auto parsed =
          ParseLaser(std::move(*bytes), fingerprint, room_dirs.size());
      if (parsed.ok()) return parsed;
      log->warn("rebuilding LMVGs: {} unusable ({})", cache_file.string(),
                parsed.status().ToString());
    }
  }
  auto tell = [&](std::string_view stage, int64_t done, int64_t total) {
    if (progress) progress(stage, done, total);
  };
  const sim::LoadRoomOptions laser_only{
      .images = false, .ground_truth = false, .laser = true};
  // 1. Vocabulary from a stride of every room's scans (label-free).
  std::vector<std::vector<sensor::LaserScan>> sampled(room_dirs.size());
  std::vector<Status> status(room_dirs.size());
  std::mutex mutex;
  int64_t done = 0;
  const int64_t n = static_cast<int64_t>(room_dirs.size());
  ParallelFor(pool, room_dirs.size(), [&](size_t r) {
    auto room = sim::LoadRoom(room_dirs[r], laser_only);
    if (!room.ok()) {
      status[r] = room.status();
      return;
    }
    auto& scans = room->session.scans;
    for (size_t i = 0; i < scans.size();
         i += static_cast<size_t>(options.vocabulary_scan_stride)) {
      sampled[r].push_back(std::move(scans[i]));
    }
    std::lock_guard<std::mutex> lock(mutex);
    tell("vocabulary scans", ++done, n);
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  std::vector<laser::ScanView> views;
  for (const auto& room : sampled) {
    for (const auto& s : room) views.push_back(laser::ViewOf(s));
  }
  LaserFeatures features;
  RC_ASSIGN_OR_RETURN(features.vocabulary, laser::Vocabulary::LearnFromScans(
                                               views, options.vocabulary));
  views.clear();
  sampled.clear();

  // 2. LMVGs, one per short tour, rooms in parallel.
  features.rooms.resize(room_dirs.size());
  done = 0;
  ParallelFor(pool, room_dirs.size(), [&](size_t r) {
    auto room = sim::LoadRoom(room_dirs[r], laser_only);
    if (!room.ok()) {
      status[r] = room.status();
      return;
    }
    auto tours = laser::BuildSessionLmvgs(room->session, features.vocabulary,
                                          options.pipeline);
    if (!tours.ok()) {
      status[r] = tours.status().WithContext("room " +
                                             room_dirs[r].filename().string());
      return;
    }
    for (auto& t : *tours) features.rooms[r].push_back(std::move(t.graph));
    std::lock_guard<std::mutex> lock(mutex);
    tell("LMVGs", ++done, n);
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);

  if (!cache_file.empty()) {
    Writer w;
    w.Raw(kLaserMagic, 8);
    w.U64(fingerprint);
    w.Bytes(laser::ToProto(features.vocabulary).SerializeAsString());
    w.U32(static_cast<uint32_t>(features.rooms.size()));
    for (const auto& graphs : features.rooms) {
      w.U32(static_cast<uint32_t>(graphs.size()));
      for (const auto& g : graphs)
        w.Bytes(lmvg::ToProto(g).SerializeAsString());
    }
    w.U32(kEndMark);
    RC_RETURN_IF_ERROR(WriteAtomically(cache_file, w.data()));
  }
  return features;
}

Result<VisionFeatures> LoadOrBuildVisionFeatures(
    const std::vector<std::filesystem::path>& room_dirs,
    const VisionFeatureOptions& options,
    const std::filesystem::path& cache_file, ThreadPool* pool,
    const StageProgress& progress) {
  RC_RETURN_IF_ERROR(options.Validate());
  auto log = Logger("core");
  const uint64_t fingerprint =
      Fingerprint(options.Describe() + "|" + RoomsKey(room_dirs));
  if (!cache_file.empty()) {
    if (auto bytes = ReadAll(cache_file)) {
      auto parsed =
          ParseVision(std::move(*bytes), fingerprint, room_dirs.size());
      if (parsed.ok()) return parsed;
      log->warn("recomputing vision parts: {} unusable ({})",
                cache_file.string(), parsed.status().ToString());
    }
  }
  RC_ASSIGN_OR_RETURN(auto extractor,
                      vision::CreateFeatureExtractor(options.features));
  VisionFeatures features;
  features.extractor = extractor->name();
  RC_ASSIGN_OR_RETURN(auto parts, vision::VisionPartExtractor::Create(
                                      options.pipeline, std::move(extractor)));
  // Images of all rooms as one job list, so both threads stay busy.
  const sim::LoadRoomOptions images_only{
      .images = true, .ground_truth = false, .laser = false};
  std::vector<sensor::RoomSession> sessions(room_dirs.size());
  for (size_t r = 0; r < room_dirs.size(); ++r) {
    RC_ASSIGN_OR_RETURN(sim::DatasetRoom room,
                        sim::LoadRoom(room_dirs[r], images_only));
    sessions[r] = std::move(room.session);
    if (static_cast<int>(sessions[r].images.size()) >
        options.max_images_per_room) {
      sessions[r].images.resize(options.max_images_per_room);
    }
  }
  std::vector<std::pair<size_t, size_t>> jobs;
  features.rooms.resize(room_dirs.size());
  for (size_t r = 0; r < sessions.size(); ++r) {
    features.rooms[r].resize(sessions[r].images.size());
    for (size_t i = 0; i < sessions[r].images.size(); ++i)
      jobs.emplace_back(r, i);
  }
  std::vector<Status> status(jobs.size());
  std::mutex mutex;
  int64_t done = 0;
  ParallelFor(pool, jobs.size(), [&](size_t j) {
    auto [r, i] = jobs[j];
    auto p = parts.Extract(vision::ViewOf(sessions[r].images[i]));
    if (!p.ok()) {
      status[j] =
          p.status().WithContext("room " + room_dirs[r].filename().string() +
                                 " image " + std::to_string(i));
      return;
    }
    features.rooms[r][i] = std::move(p->features);
    std::lock_guard<std::mutex> lock(mutex);
    if (progress)
      progress("vision parts", ++done, static_cast<int64_t>(jobs.size()));
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);

  if (!cache_file.empty()) {
    Writer w;
    w.Raw(kVisionMagic, 8);
    w.U64(fingerprint);
    w.Bytes(features.extractor);
    w.U32(static_cast<uint32_t>(features.rooms.size()));
    for (const auto& images : features.rooms) {
      w.U32(static_cast<uint32_t>(images.size()));
      for (const auto& m : images) {
        w.U32(static_cast<uint32_t>(m.rows()));
        w.U32(static_cast<uint32_t>(m.cols()));
        w.Raw(m.data(), sizeof(float) * m.size());
      }
    }
    w.U32(kEndMark);
    RC_RETURN_IF_ERROR(WriteAtomically(cache_file, w.data()));
  }
  return features;
}

}  // namespace roomcat::eval
