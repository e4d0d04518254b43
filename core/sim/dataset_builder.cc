#include "core/sim/dataset_builder.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/logging.h"
#include "core/common/options.h"
#include "core/common/thread_pool.h"
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"
#include "core/sim/images.h"
#include "core/sim/room_scene.h"

namespace roomcat::sim {
namespace fs = std::filesystem;
namespace {

// DR proportions (SPEC §11): LR CO BA KI BE WC.
const std::map<std::string, int>& DrLikeCounts() {
  static const std::map<std::string, int> kCounts = {
      {"living_room", 21}, {"corridor", 6}, {"bathroom", 35},
      {"kitchen", 21},     {"bedroom", 28}, {"toilet", 12}};
  return kCounts;
}
// Rooms whose free space offers less clearance than this are not simulated:
// the robot would not fit at all.
constexpr double kMinFeasibleClearance = 0.10;
// Errors kept in a survey report.
constexpr size_t kMaxSurveyErrors = 10;

// A room that may be simulated: where it comes from and what it is.
struct Candidate {
  std::string plan_path;  // r2v plan file, or "" for procedural
  int flat_index = -1;    // procedural flat
  int region = 0;
  std::string category;
  double area_m2 = 0.0;
};

Result<FloorPlan> LoadPlan(const DatasetBuildOptions& o, const Candidate& c) {
  if (c.plan_path.empty())
    return GenerateProceduralFlat(o.seed, c.flat_index, o.procedural);
  return ParseR2vPlan(c.plan_path, o.r2v);
}

bool Feasible(const FloorPlan& plan, const PlanRooms& rooms,
              const RoomRegion& room, const DatasetBuildOptions& o) {
  const cv::Mat1b free_mask =
      RoomFreeMask(plan, rooms, room, o.simulation.scene);
  cv::Mat dist;
  cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double max_dist = 0;
  cv::minMaxLoc(dist, nullptr, &max_dist);
  return max_dist * rooms.grid.resolution >= kMinFeasibleClearance;
}

struct PlanResult {
  bool ok = false;
  std::string error;
  int ambiguous = 0, slivers = 0, outside = 0;
  double bbox_area = 0.0;
  std::vector<Candidate> candidates;
};

PlanResult ExaminePlan(const fs::path& path, const DatasetBuildOptions& o,
                       bool check_feasible) {
  PlanResult r;
  auto plan = ParseR2vPlan(path, o.r2v);
  if (!plan.ok()) {
    r.error = plan.status().message();
    return r;
  }
  auto rooms = ExtractRooms(*plan, o.extraction);
  if (!rooms.ok()) {
    r.error = rooms.status().message();
    return r;
  }
  r.ok = true;
  r.ambiguous = rooms->ambiguous_regions;
  r.slivers = rooms->sliver_regions;
  r.outside = rooms->outside_labels;
  const Box b = PlanBounds(*plan);
  r.bbox_area = b.width() * b.height();
  for (const RoomRegion* room : rooms->Usable(o.extraction)) {
    if (check_feasible && !Feasible(*plan, *rooms, *room, o)) continue;
    r.candidates.push_back(
        {path.string(), -1, room->region, room->category, room->area_m2});
  }
  return r;
}

Result<std::vector<fs::path>> ListPlans(const fs::path& dir) {
  if (!fs::is_directory(dir))
    return NotFoundError(dir.string() + ": no such plans folder");
  std::vector<fs::path> plans;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".txt")
      plans.push_back(e.path());
  }
  std::sort(plans.begin(), plans.end());
  if (plans.empty()) return NotFoundError(dir.string() + ": no .txt plans");
  return plans;
}

std::string Lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string RoomId(const std::string& category, int index) {
  const auto& cats = CategorySet::Default();
  auto id = cats.Find(category);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%s-%03d", Lower(cats.abbrev(*id)).c_str(),
                index);
  return buf;
}

v1::RoomGeometry GeometryOf(const FloorPlan& plan, const PlanRooms& rooms,
                            const RoomRegion& room, const RoomScene& scene,
                            const SceneOptions& so) {
  v1::RoomGeometry g;
  for (const auto& s : scene.segments) {
    auto* q = g.add_segments();
    q->set_kind(
        static_cast<v1::GeometrySegment::Kind>(static_cast<int>(s.kind)));
    q->set_x1(s.segment.a.x);
    q->set_y1(s.segment.a.y);
    q->set_x2(s.segment.b.x);
    q->set_y2(s.segment.b.y);
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::Mat1b mask = rooms.Mask(room.region);
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  size_t best = 0;
  for (size_t i = 1; i < contours.size(); ++i) {
    if (cv::contourArea(contours[i]) > cv::contourArea(contours[best]))
      best = i;
  }
  if (!contours.empty()) {
    for (const auto& c : contours[best]) {
      const cv::Point2d p = rooms.grid.CellCenter(c.x, c.y);
      auto* q = g.add_outline();
      q->set_x(p.x);
      q->set_y(p.y);
    }
  }
  for (const auto& f : plan.fixtures) {
    auto* q = g.add_fixtures();
    q->set_label(f.label);
    q->set_x0(f.box.x0);
    q->set_y0(f.box.y0);
    q->set_x1(f.box.x1);
    q->set_y1(f.box.y1);
    q->set_obstacle(std::find(so.obstacle_labels.begin(),
                              so.obstacle_labels.end(),
                              f.label) != so.obstacle_labels.end());
  }
  return g;
}

// One selected room with its assigned id and images.
struct Job {
  Candidate candidate;
  std::string room_id;
  std::vector<fs::path> image_files;  // Places365 photos
  int generated_images = 0;           // or this many generated pictures
};

// The simulation with the odometry drift at its level.
RoomSimulationOptions ScaledSimulation(const DatasetBuildOptions& o) {
  RoomSimulationOptions s = o.simulation;
  s.odometry.translation_sigma_per_m *= o.odometry_noise_scale;
  s.odometry.heading_sigma_rad_per_m *= o.odometry_noise_scale;
  s.odometry.rotation_sigma_per_rad *= o.odometry_noise_scale;
  return s;
}

Status BuildRoom(const DatasetBuildOptions& o, const Job& job) {
  RC_ASSIGN_OR_RETURN(FloorPlan plan, LoadPlan(o, job.candidate));
  RC_ASSIGN_OR_RETURN(PlanRooms rooms, ExtractRooms(plan, o.extraction));
  const RoomRegion* room = nullptr;
  for (const auto& r : rooms.rooms) {
    if (r.region == job.candidate.region) room = &r;
  }
  if (room == nullptr)
    return InternalError("room region vanished on re-extraction");
  const uint64_t seed = MixSeed(o.seed, HashString(job.room_id.c_str()));
  RC_ASSIGN_OR_RETURN(SimulatedRoom sim,
                      SimulateRoom(plan, rooms, *room, ScaledSimulation(o),
                                   seed));

  v1::RoomMetadata m;
  m.set_room_id(job.room_id);
  m.set_category(room->category);
  m.set_flat_id(plan.id);
  m.set_source(plan.source);
  for (const auto& l : room->labels) m.add_labels(l);
  m.set_area_m2(room->area_m2);
  m.set_bbox_width_m(room->bbox.width * rooms.grid.resolution);
  m.set_bbox_height_m(room->bbox.height * rooms.grid.resolution);
  m.set_doors_open(sim.scene.doors_open);
  m.set_doors_closed(sim.scene.doors_closed);
  m.set_clearance_m(sim.scene.free_space.clearance_used);
  m.set_laser_file(kLaserFile);
  m.set_ground_truth_file(kGroundTruthFile);
  m.set_seed(seed);
  m.set_metres_per_pixel(plan.metres_per_pixel);
  std::vector<sensor::LaserScan> scans;
  std::vector<sensor::Odometry> odometry;
  std::vector<StampedPose> truth;
  for (const auto& t : sim.tours) {
    auto* q = m.add_tours();
    q->set_first_scan(static_cast<int>(scans.size()));
    q->set_scans(static_cast<int>(t.scans.size()));
    q->set_path_length_m(t.path_length_m);
    q->set_rotation_rad(t.rotation_rad);
    const double duration =
        t.scans.size() > 1 ? t.scans.back().stamp - t.scans.front().stamp : 0;
    q->set_speed_mps(duration > 0 ? t.path_length_m / duration : 0.0);
    for (size_t i = 0; i < t.scans.size(); ++i) {
      scans.push_back(t.scans[i]);
      odometry.push_back({t.scans[i].stamp, t.odometry[i], std::nullopt});
      truth.push_back({t.scans[i].stamp, t.truth[i]});
    }
  }
  m.set_scans(static_cast<int>(scans.size()));
  std::vector<std::string> image_bytes;
  for (size_t i = 0; i < job.image_files.size(); ++i) {
    RC_ASSIGN_OR_RETURN(std::string bytes, ReadBytes(job.image_files[i]));
    char name[32];
    std::snprintf(name, sizeof(name), "%03zu%s", i,
                  job.image_files[i].extension().c_str());
    m.add_images(name);
    // Record class/split/file, not the absolute path: the folder is the user's.
    const fs::path& f = job.image_files[i];
    m.add_image_sources(
        "places365/" + f.parent_path().parent_path().filename().string() + "/" +
        f.parent_path().filename().string() + "/" + f.filename().string());
    image_bytes.push_back(std::move(bytes));
  }
  for (int i = 0; i < job.generated_images; ++i) {
    RC_ASSIGN_OR_RETURN(
        std::string bytes,
        GenerateRoomImage(room->category,
                          MixSeed(seed, 100 + static_cast<uint64_t>(i))));
    char name[32];
    std::snprintf(name, sizeof(name), "%03d.png", i);
    m.add_images(name);
    m.add_image_sources("generated");
    image_bytes.push_back(std::move(bytes));
  }
  *m.mutable_geometry() =
      GeometryOf(plan, rooms, *room, sim.scene, o.simulation.scene);
  return WriteRoom(o.out / kRoomsDir / job.room_id, m, scans, odometry, truth,
                   image_bytes);
}

}  // namespace

v1::DatasetSensor SensorOf(const DatasetBuildOptions& o) {
  const LaserModelOptions& l = o.simulation.laser;
  v1::DatasetSensor s;
  s.set_laser_model(l.model);
  s.set_beams(l.beams);
  s.set_angle_increment_rad(l.angle_increment_rad);
  s.set_range_min_m(l.range_min_m);
  s.set_range_max_m(l.range_max_m);
  s.set_noise_sigma_near_m(l.noise_sigma_near_m);
  s.set_noise_sigma_far_fraction(l.noise_sigma_far_fraction);
  s.set_dropout_rate(l.dropout_probability);
  s.set_dark_segment_fraction(o.simulation.dark_segment_fraction);
  s.set_dark_loss_probability(l.dark_loss_probability);
  s.set_odometry_noise_scale(o.odometry_noise_scale);
  return s;
}

Status DatasetBuildOptions::Validate() const {
  RC_RETURN_IF_ERROR(simulation.Validate());
  RC_RETURN_IF_ERROR(
      CheckRange("odometry_noise_scale", odometry_noise_scale, 0.0, 100.0));
  RC_RETURN_IF_ERROR(extraction.Validate());
  RC_RETURN_IF_ERROR(r2v.Validate());
  RC_RETURN_IF_ERROR(procedural.Validate());
  if (preset != "procedural" && preset != "dr-like" && preset != "large") {
    return InvalidArgumentError("unknown preset \"" + preset +
                                "\" (known: procedural, dr-like, large)");
  }
  if (images != "auto" && images != "places365" && images != "generated" &&
      images != "none") {
    return InvalidArgumentError(
        "images must be auto, places365, generated or none, got \"" + images +
        "\"");
  }
  if (out.empty()) return InvalidArgumentError("no output folder given");
  if (rooms_per_category < 0)
    return InvalidArgumentError("rooms_per_category must be >= 0");
  if (large_rooms_per_category < 100) {
    return InvalidArgumentError(
        "large_rooms_per_category must be >= 100 (SPEC §11)");
  }
  if (min_images < 0 || max_images < min_images) {
    return InvalidArgumentError("need 0 <= min_images <= max_images");
  }
  if (max_procedural_flats < 1)
    return InvalidArgumentError("max_procedural_flats must be >= 1");
  return Status::Ok();
}

Result<std::vector<int>> PresetQuota(const DatasetBuildOptions& o) {
  const auto& cats = CategorySet::Default();
  std::vector<int> quota(static_cast<size_t>(cats.size()), 0);
  for (int c = 0; c < cats.size(); ++c) {
    int n = 0;
    if (o.rooms_per_category > 0) {
      n = o.rooms_per_category;
    } else if (o.preset == "large") {
      n = o.large_rooms_per_category;
    } else {
      auto it = DrLikeCounts().find(cats.name(c));
      n = it == DrLikeCounts().end() ? 0 : it->second;
    }
    quota[static_cast<size_t>(c)] = n;
  }
  return quota;
}

Result<PlanSurvey> SurveyPlans(const fs::path& plans_dir,
                               const RoomExtractionOptions& extraction,
                               const R2vOptions& r2v) {
  RC_ASSIGN_OR_RETURN(std::vector<fs::path> plans, ListPlans(plans_dir));
  DatasetBuildOptions o;
  o.extraction = extraction;
  o.r2v = r2v;
  std::vector<PlanResult> results(plans.size());
  ThreadPool pool;
  ParallelFor(&pool, plans.size(),
              [&](size_t i) { results[i] = ExaminePlan(plans[i], o, false); });
  PlanSurvey s;
  s.plans = static_cast<int>(plans.size());
  for (const auto& r : results) {
    if (!r.ok) {
      ++s.failed_plans;
      if (s.errors.size() < kMaxSurveyErrors) s.errors.push_back(r.error);
      continue;
    }
    s.ambiguous_regions += r.ambiguous;
    s.sliver_regions += r.slivers;
    s.outside_labels += r.outside;
    s.flat_bbox_areas.push_back(r.bbox_area);
    for (const auto& c : r.candidates) s.areas[c.category].push_back(c.area_m2);
  }
  return s;
}

Result<v1::DatasetManifest> BuildDataset(
    const DatasetBuildOptions& o,
    const std::function<void(int, int)>& progress) {
  RC_RETURN_IF_ERROR(o.Validate());
  auto log = Logger("core");
  if (fs::exists(o.out) && !(fs::is_directory(o.out) && fs::is_empty(o.out))) {
    return FailedPreconditionError(
        o.out.string() +
        " exists and is not an empty folder; choose a new one");
  }
  const auto& cats = CategorySet::Default();
  RC_ASSIGN_OR_RETURN(std::vector<int> quota, PresetQuota(o));
  ThreadPoolOptions pool_options;
  pool_options.num_threads = o.threads;
  ThreadPool pool(pool_options);

  // 1. Candidates per category.
  std::vector<std::vector<Candidate>> chosen(static_cast<size_t>(cats.size()));
  if (o.preset == "procedural") {
    auto filled = [&] {
      for (int c = 0; c < cats.size(); ++c) {
        if (chosen[static_cast<size_t>(c)].size() <
            static_cast<size_t>(quota[static_cast<size_t>(c)])) {
          return false;
        }
      }
      return true;
    };
    for (int flat = 0; !filled(); ++flat) {
      if (flat >= o.max_procedural_flats) {
        return FailedPreconditionError(
            "procedural flats do not give the requested rooms");
      }
      RC_ASSIGN_OR_RETURN(FloorPlan plan,
                          GenerateProceduralFlat(o.seed, flat, o.procedural));
      RC_ASSIGN_OR_RETURN(PlanRooms rooms, ExtractRooms(plan, o.extraction));
      for (const RoomRegion* r : rooms.Usable(o.extraction)) {
        auto id = cats.Find(r->category);
        if (!id.ok()) continue;
        auto& list = chosen[static_cast<size_t>(*id)];
        if (list.size() >= static_cast<size_t>(quota[static_cast<size_t>(*id)]))
          continue;
        if (!Feasible(plan, rooms, *r, o)) continue;
        list.push_back({"", flat, r->region, r->category, r->area_m2});
      }
    }
  } else {
    RC_ASSIGN_OR_RETURN(std::vector<fs::path> plans, ListPlans(o.plans_dir));
    std::vector<PlanResult> results(plans.size());
    ParallelFor(&pool, plans.size(),
                [&](size_t i) { results[i] = ExaminePlan(plans[i], o, true); });
    int failed = 0;
    for (const auto& r : results) {
      if (!r.ok) {
        ++failed;
        continue;
      }
      for (const auto& c : r.candidates) {
        auto id = cats.Find(c.category);
        if (id.ok()) chosen[static_cast<size_t>(*id)].push_back(c);
      }
    }
    if (failed > 0)
      log->warn("{} of {} plans could not be used", failed, plans.size());
    std::mt19937_64 rng(MixSeed(o.seed, 7));
    for (int c = 0; c < cats.size(); ++c) {
      auto& list = chosen[static_cast<size_t>(c)];
      const size_t want = static_cast<size_t>(quota[static_cast<size_t>(c)]);
      if (list.size() < want) {
        return FailedPreconditionError(
            "the plans give only " + std::to_string(list.size()) + " " +
            cats.name(c) + " rooms, " + std::to_string(want) + " requested");
      }
      std::shuffle(list.begin(), list.end(), rng);
      list.resize(want);
      // Stable order within a category: by plan, then region.
      std::sort(list.begin(), list.end(),
                [](const Candidate& a, const Candidate& b) {
                  return std::tie(a.plan_path, a.region) <
                         std::tie(b.plan_path, b.region);
                });
    }
  }

  // 2. Room ids and images.
  std::string images = o.images;
  if (images == "auto")
    images = fs::is_directory(o.images_dir) ? "places365" : "generated";
  std::vector<Job> jobs;
  std::map<std::string, std::vector<fs::path>> pools;
  std::map<std::string, int> pool_users;
  for (int c = 0; c < cats.size(); ++c) {
    for (size_t i = 0; i < chosen[static_cast<size_t>(c)].size(); ++i) {
      Job j;
      j.candidate = chosen[static_cast<size_t>(c)][i];
      j.room_id = RoomId(cats.name(c), static_cast<int>(i));
      jobs.push_back(std::move(j));
    }
    pool_users[Places365ClassFor(cats.name(c))] +=
        static_cast<int>(chosen[static_cast<size_t>(c)].size());
  }
  std::mt19937_64 image_rng(MixSeed(o.seed, 11));
  std::uniform_int_distribution<int> image_count(o.min_images, o.max_images);
  std::map<std::string, size_t> pool_next;
  int short_rooms = 0;
  for (auto& j : jobs) {
    const int want = image_count(image_rng);
    if (images == "generated") {
      j.generated_images = want;
    } else if (images == "places365") {
      const std::string cls = Places365ClassFor(j.candidate.category);
      if (cls.empty()) continue;
      if (!pools.count(cls)) {
        RC_ASSIGN_OR_RETURN(pools[cls],
                            ListPlaces365(o.images_dir, cls, o.image_splits));
        std::shuffle(pools[cls].begin(), pools[cls].end(), image_rng);
      }
      // Disjoint pools: each room takes at most its fair share of the class.
      const size_t fair =
          pools[cls].size() / static_cast<size_t>(std::max(1, pool_users[cls]));
      const size_t n = std::min(static_cast<size_t>(want), fair);
      if (n < static_cast<size_t>(o.min_images)) ++short_rooms;
      size_t& next = pool_next[cls];
      j.image_files.assign(pools[cls].begin() + static_cast<long>(next),
                           pools[cls].begin() + static_cast<long>(next + n));
      next += n;
    }
  }
  if (short_rooms > 0) {
    log->warn(
        "{} rooms got fewer than {} photos: the Places365 pools are too small "
        "for "
        "disjoint sets of that size",
        short_rooms, o.min_images);
  }

  // 3. Simulate and write, in parallel; every room has its own seed.
  std::error_code ec;
  fs::create_directories(o.out / kRoomsDir, ec);
  if (ec)
    return InternalError(o.out.string() + ": cannot create: " + ec.message());
  std::vector<Status> status(jobs.size());
  std::mutex progress_mutex;
  int done = 0;
  if (progress) progress(0, static_cast<int>(jobs.size()));
  ParallelFor(&pool, jobs.size(), [&](size_t i) {
    status[i] = BuildRoom(o, jobs[i]);
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(++done, static_cast<int>(jobs.size()));
    }
  });
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!status[i].ok())
      return status[i].WithContext("room " + jobs[i].room_id);
  }

  // 4. The manifest last: a folder without one is an unfinished build.
  v1::DatasetManifest manifest;
  manifest.set_format_version(1);
  manifest.set_preset(o.preset);
  manifest.set_seed(o.seed);
  manifest.set_source(o.preset == "procedural"
                          ? "procedural"
                          : "r2v:" + o.plans_dir.filename().string());
  manifest.set_images_source(images);
  manifest.set_generator("roomcat 0.1.0");
  {
    const v1::DatasetSensor sensor = SensorOf(o);
    DatasetBuildOptions defaults;
    if (sensor.SerializeAsString() != SensorOf(defaults).SerializeAsString()) {
      *manifest.mutable_sensor() = sensor;
    }
  }
  for (const auto& j : jobs) {
    auto* e = manifest.add_rooms();
    e->set_room_id(j.room_id);
    e->set_category(j.candidate.category);
    e->set_flat_id(j.candidate.plan_path.empty()
                       ? "proc-" + std::to_string(o.seed) + "-" +
                             std::to_string(j.candidate.flat_index)
                       : fs::path(j.candidate.plan_path).stem().string());
  }
  for (int c = 0; c < cats.size(); ++c) {
    auto* cc = manifest.add_category_counts();
    cc->set_category(cats.name(c));
    cc->set_rooms(static_cast<int>(chosen[static_cast<size_t>(c)].size()));
  }
  RC_RETURN_IF_ERROR(WriteTextProto(o.out / kManifestFile, manifest));
  return manifest;
}

}  // namespace roomcat::sim
