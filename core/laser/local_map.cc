#include "core/laser/local_map.h"

#include <cmath>
#include <numbers>

#include "core/common/options.h"

namespace roomcat::laser {
namespace {

std::int64_t Key(std::int64_t cx, std::int64_t cy) {
  return (cx << 32) ^ (cy & 0xffffffffLL);
}

}  // namespace

Status LocalMapOptions::Validate() const {
  RC_RETURN_IF_ERROR(registration.Validate());
  return FirstError({
      CheckRange("local_map.scans_per_map", scans_per_map, 1, 1e7),
      CheckPositive("local_map.merge_distance", merge_distance),
      CheckRange("local_map.merge_normal_angle", merge_normal_angle, 0.0,
                 std::numbers::pi),
  });
}

LocalMapBuilder::LocalMapBuilder(const Vocabulary* vocabulary,
                                 LocalMapOptions options)
    : vocabulary_(vocabulary),
      options_(options),
      registration_(options.registration) {}

Status LocalMapBuilder::AddScan(const ScanView& scan, const Pose2& odometry) {
  if (vocabulary_ == nullptr || vocabulary_->empty()) {
    return FailedPreconditionError("local map: no part vocabulary");
  }
  RC_ASSIGN_OR_RETURN(ParsedScan parsed, vocabulary_->Parse(scan));
  return AddParsedScan(scan, parsed, odometry);
}

Status LocalMapBuilder::AddParsedScan(const ScanView& scan,
                                      const ParsedScan& parsed,
                                      const Pose2& odometry) {
  RC_RETURN_IF_ERROR(options_.Validate());
  if (!odometry.IsFinite())
    return InvalidArgumentError("local map: odometry pose is not finite");
  const Pose2 step = Between(last_odometry_, odometry);
  const Pose2 seed = map_.poses.empty() ? Pose2{} : map_.poses.back() * step;
  RC_ASSIGN_OR_RETURN(
      RegistrationResult reg,
      registration_.AddScan(
          scan, seed,
          map_.poses.empty() ? std::nullopt : std::optional<Pose2>(step)));
  last_odometry_ = odometry;
  if (reg.used_seed && !map_.poses.empty()) ++map_.seed_fallbacks;
  map_.poses.push_back(reg.pose);
  for (const Layer3Part& p : parsed.layer3) {
    lmvg::Node node;
    node.eta = p.eta;
    node.part_type = p.type;
    node.position = reg.pose.Apply(p.position);
    node.normal = reg.pose.Rotate(p.normal);
    for (int k : p.subparts) {
      const Fragment& f = parsed.layer1[k];
      node.subparts.push_back(
          {reg.pose.Apply(f.midpoint), reg.pose.Rotate(f.normal), f.length});
    }
    MergePart(node);
  }
  return Status::Ok();
}

void LocalMapBuilder::MergePart(const lmvg::Node& part) {
  const double cell = options_.merge_distance;
  const auto cx =
      static_cast<std::int64_t>(std::floor(part.position.x() / cell));
  const auto cy =
      static_cast<std::int64_t>(std::floor(part.position.y() / cell));
  const double cos_limit = std::cos(options_.merge_normal_angle);
  int best = -1;
  double best_d2 = cell * cell;
  for (std::int64_t dx = -1; dx <= 1; ++dx) {
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      const auto it = part_grid_.find(Key(cx + dx, cy + dy));
      if (it == part_grid_.end()) continue;
      for (int m : it->second) {
        const lmvg::Node& q = map_.parts[m];
        const double d2 = (q.position - part.position).squaredNorm();
        if (d2 <= best_d2 && q.normal.dot(part.normal) >= cos_limit) {
          best_d2 = d2;
          best = m;
        }
      }
    }
  }
  if (best >= 0) {
    // A repeated observation: the first sighting keeps its geometry (its
    // sub-parts stay consistent with it); the count records the evidence.
    ++map_.observations[best];
    return;
  }
  part_grid_[Key(cx, cy)].push_back(static_cast<int>(map_.parts.size()));
  map_.parts.push_back(part);
  map_.observations.push_back(1);
}

LocalMap LocalMapBuilder::Finish() {
  map_.points = registration_.points();
  LocalMap out = std::move(map_);
  map_ = LocalMap{};
  part_grid_.clear();
  registration_.Reset();
  last_odometry_ = Pose2{};
  return out;
}

}  // namespace roomcat::laser
