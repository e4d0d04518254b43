#include "client/dataset_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "client/parse_number.h"
#include "client/progress.h"
#include "core/common/categories.h"
#include "core/sim/dataset.h"
#include "core/sim/dataset_builder.h"
#ifdef ROOMCAT_CLI_ROSBAG
#include "client/rosbag_command.h"
#endif

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;

constexpr char kDefaultPlans[] = "../shared/data/r2v/plans";
constexpr char kDefaultImages[] = "../shared/data/places365";

void Usage() {
  std::fprintf(stderr,
               "usage: roomcat dataset build --preset dr-like|large|procedural "
               "--seed N --out DIR\n"
               "                             [--plans DIR] [--images "
               "DIR|generated|none]\n"
               "                             [--rooms-per-category K] "
               "[--scans-per-tour N]\n"
               "                             [--threads T]\n"
               "                             [--laser-model urg-04lx|lidar-360|scanner-270]\n"
               "                             [--dropout-rate R] [--dark-segments F]\n"
               "                             [--range-noise F] [--odometry-noise-scale S]\n"
               "       roomcat dataset stats DIR\n"
               "       roomcat dataset plans [--plans DIR]\n"
               "       roomcat dataset import-rosbag BAG... --out DIR [options]\n"
               "       roomcat dataset export-rosbag ROOM_DIR... --out BAG "
               "[--format ros2|ros1]\n"
               "  --plans defaults to %s, --images to %s (generated images "
               "when absent)\n",
               kDefaultPlans, kDefaultImages);
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

int Build(const std::vector<std::string>& args) {
  sim::DatasetBuildOptions o;
  o.plans_dir = kDefaultPlans;
  o.images_dir = kDefaultImages;
  bool have_preset = false, have_seed = false;
  // Sensor options (core/sim/DATASET.md "Sensors"), applied after the loop
  // so that their order does not matter.
  std::string laser_model = "urg-04lx";
  double dropout_rate = -1, range_noise = -1;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (i + 1 >= args.size()) {
      std::fprintf(stderr, "roomcat dataset build: %s needs a value\n",
                   a.c_str());
      Usage();
      return 2;
    }
    const std::string& v = args[++i];
    long long n = 0;
    if (a == "--preset") {
      o.preset = v;
      have_preset = true;
    } else if (a == "--seed") {
      if (!ParseNumber(v, &n) || n < 0) {
        std::fprintf(
            stderr,
            "roomcat dataset build: --seed must be a non-negative integer\n");
        return 2;
      }
      o.seed = static_cast<uint64_t>(n);
      have_seed = true;
    } else if (a == "--out") {
      o.out = v;
    } else if (a == "--plans") {
      o.plans_dir = v;
    } else if (a == "--images") {
      if (v == "none" || v == "generated") {
        o.images = v;
      } else {
        o.images = "places365";
        o.images_dir = v;
      }
    } else if (a == "--laser-model") {
      laser_model = v;
    } else if (a == "--dropout-rate" || a == "--dark-segments" ||
               a == "--range-noise" || a == "--odometry-noise-scale") {
      double x = 0;
      const double hi = a == "--odometry-noise-scale" ? 100.0 : 1.0;
      if (!ParseNumber(v, &x) || x < 0 || x > hi) {
        std::fprintf(stderr, "roomcat dataset build: %s must be a number in [0, %g], got \"%s\"\n",
                     a.c_str(), hi, v.c_str());
        return 2;
      }
      if (a == "--dropout-rate") dropout_rate = x;
      if (a == "--dark-segments") o.simulation.dark_segment_fraction = x;
      if (a == "--range-noise") range_noise = x;
      if (a == "--odometry-noise-scale") o.odometry_noise_scale = x;
    } else if (a == "--rooms-per-category" || a == "--scans-per-tour" ||
               a == "--threads") {
      if (!ParseNumber(v, &n) || n < 0 || n > 1000000) {
        std::fprintf(
            stderr,
            "roomcat dataset build: %s must be a non-negative integer\n",
            a.c_str());
        return 2;
      }
      if (a == "--rooms-per-category")
        o.rooms_per_category = static_cast<int>(n);
      if (a == "--scans-per-tour")
        o.simulation.tour.scans_per_tour = static_cast<int>(n);
      if (a == "--threads") o.threads = static_cast<int>(n);
    } else {
      std::fprintf(stderr, "roomcat dataset build: unknown option %s\n",
                   a.c_str());
      Usage();
      return 2;
    }
  }
  if (!have_preset || !have_seed || o.out.empty()) {
    std::fprintf(
        stderr,
        "roomcat dataset build: --preset, --seed and --out are required\n");
    Usage();
    return 2;
  }
  if (o.preset != "procedural" && o.preset != "dr-like" &&
      o.preset != "large") {
    std::fprintf(stderr, "roomcat dataset build: unknown preset \"%s\"\n",
                 o.preset.c_str());
    Usage();
    return 2;
  }
  {
    auto model = sim::NamedLaserModel(laser_model);
    if (!model.ok()) {
      std::fprintf(stderr, "roomcat dataset build: --laser-model: %s\n",
                   std::string(model.status().message()).c_str());
      return 2;
    }
    o.simulation.laser = *model;
    if (dropout_rate >= 0) o.simulation.laser.dropout_probability = dropout_rate;
    if (range_noise >= 0) o.simulation.laser.noise_sigma_far_fraction = range_noise;
  }
  if (o.images == "auto" && !fs::is_directory(o.images_dir))
    o.images = "generated";
  const auto t0 = std::chrono::steady_clock::now();
  ProgressBar bar("building " + o.preset);
  auto manifest = sim::BuildDataset(o, [&bar](int done, int total) {
    const std::string detail = std::to_string(done) + "/" + std::to_string(total) + " rooms";
    if (done == total) {
      bar.Done(detail);
    } else {
      bar.Update(total > 0 ? static_cast<double>(done) / total : 0.0, detail);
    }
  });
  if (!manifest.ok()) {
    std::fprintf(stderr, "\nroomcat dataset build: %s\n",
                 manifest.status().ToString().c_str());
    return 1;
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  std::printf("built %s: preset %s, seed %llu, %d rooms, images %s, laser %s, %.1f s\n",
              o.out.c_str(), o.preset.c_str(),
              static_cast<unsigned long long>(o.seed), manifest->rooms_size(),
              manifest->images_source().c_str(), o.simulation.laser.model.c_str(), secs);
  for (const auto& c : manifest->category_counts()) {
    std::printf("  %-12s %d\n", c.category().c_str(), c.rooms());
  }
  return 0;
}

int Stats(const std::vector<std::string>& args) {
  if (args.size() != 1) {
    Usage();
    return 2;
  }
  auto ds = sim::LoadDataset(args[0]);
  if (!ds.ok()) {
    std::fprintf(stderr, "roomcat dataset stats: %s\n",
                 ds.status().ToString().c_str());
    return 1;
  }
  struct Acc {
    int rooms = 0, tours = 0, scans = 0, images = 0;
    std::vector<double> areas;
    std::set<std::string> flats;
  };
  std::map<std::string, Acc> acc;
  sim::LoadRoomOptions lo;
  lo.images = false;
  lo.laser = false;
  for (const auto& dir : ds->room_dirs) {
    auto room = sim::LoadRoom(dir, lo);
    if (!room.ok()) {
      std::fprintf(stderr, "roomcat dataset stats: %s\n",
                   room.status().ToString().c_str());
      return 1;
    }
    Acc& a = acc[room->metadata.category()];
    ++a.rooms;
    a.tours += room->metadata.tours_size();
    a.scans += room->metadata.scans();
    a.images += room->metadata.images_size();
    a.areas.push_back(room->metadata.area_m2());
    a.flats.insert(room->metadata.flat_id());
  }
  const auto& m = ds->manifest;
  std::printf(
      "dataset %s: preset %s, seed %llu, source %s, images %s, %d rooms\n",
      args[0].c_str(), m.preset().c_str(),
      static_cast<unsigned long long>(m.seed()), m.source().c_str(),
      m.images_source().c_str(), m.rooms_size());
  std::printf("%-4s %-12s %5s %5s %6s %7s %7s   area m2: %5s %5s %5s\n", "cat",
              "name", "rooms", "flats", "tours", "scans", "images", "min",
              "med", "max");
  const auto& cats = CategorySet::Default();
  std::vector<std::string> order;
  for (int c = 0; c < cats.size(); ++c) order.push_back(cats.name(c));
  for (const auto& [name, a] : acc) {
    if (std::find(order.begin(), order.end(), name) == order.end())
      order.push_back(name);
  }
  for (const auto& name : order) {
    auto it = acc.find(name);
    if (it == acc.end()) continue;
    const Acc& a = it->second;
    auto id = cats.Find(name);
    std::printf(
        "%-4s %-12s %5d %5zu %6d %7d %7d            %5.1f %5.1f %5.1f\n",
        id.ok() ? cats.abbrev(*id).c_str() : "?", name.c_str(), a.rooms,
        a.flats.size(), a.tours, a.scans, a.images, Percentile(a.areas, 0),
        Percentile(a.areas, 0.5), Percentile(a.areas, 1));
  }
  return 0;
}

int Plans(const std::vector<std::string>& args) {
  fs::path plans = kDefaultPlans;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--plans" && i + 1 < args.size()) {
      plans = args[++i];
    } else {
      Usage();
      return 2;
    }
  }
  auto s = sim::SurveyPlans(plans);
  if (!s.ok()) {
    std::fprintf(stderr, "roomcat dataset plans: %s\n",
                 s.status().ToString().c_str());
    return 1;
  }
  std::printf(
      "%d plans (%d unusable), %d ambiguous regions (two categories, left "
      "out), "
      "%d slivers < 0.4 m2, %d labels outside the flat\n",
      s->plans, s->failed_plans, s->ambiguous_regions, s->sliver_regions,
      s->outside_labels);
  std::printf("flat bounding box m2: p5 %.1f  median %.1f  p95 %.1f\n",
              Percentile(s->flat_bbox_areas, 0.05),
              Percentile(s->flat_bbox_areas, 0.5),
              Percentile(s->flat_bbox_areas, 0.95));
  std::printf("%-12s %6s   room area m2: %5s %5s %5s %5s\n", "category",
              "rooms", "p5", "med", "p95", "max");
  const auto& cats = CategorySet::Default();
  for (int c = 0; c < cats.size(); ++c) {
    const auto it = s->areas.find(cats.name(c));
    const std::vector<double> a =
        it == s->areas.end() ? std::vector<double>{} : it->second;
    std::printf("%-12s %6zu                 %5.2f %5.2f %5.2f %5.1f\n",
                cats.name(c).c_str(), a.size(), Percentile(a, 0.05),
                Percentile(a, 0.5), Percentile(a, 0.95), Percentile(a, 1.0));
  }
  for (const auto& e : s->errors) std::printf("  unusable: %s\n", e.c_str());
  return 0;
}

}  // namespace

int RunDatasetCommand(const std::vector<std::string>& args) {
  if (args.empty()) {
    Usage();
    return 2;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "build") return Build(rest);
  if (args[0] == "stats") return Stats(rest);
  if (args[0] == "plans") return Plans(rest);
#ifdef ROOMCAT_CLI_ROSBAG
  if (args[0] == "import-rosbag") return RunImportRosbag(rest);
  if (args[0] == "export-rosbag") return RunExportRosbag(rest);
#endif
  Usage();
  return 2;
}

}  // namespace roomcat::client
