#include "core/laser/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/common/logging.h"
#include "core/common/options.h"

namespace roomcat::laser {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

Pose2 ToPose2(const sensor::Pose2D& p) { return {p.x, p.y, p.yaw}; }

}  // namespace

Status PipelineOptions::Validate() const {
  RC_RETURN_IF_ERROR(local_map.Validate());
  RC_RETURN_IF_ERROR(lmvg.Validate());
  return FirstError(
      {CheckRange("pipeline.min_tour_scans", min_tour_scans, 1, 1e7),
       CheckRange("pipeline.min_parts", min_parts, 0, 1e7),
       CheckRange("pipeline.path_break_gap_s", path_break_gap_s, 1e-3, 1e9)});
}

TourCutter::TourCutter(const PipelineOptions& options)
    : tour_(options.local_map.scans_per_map),
      min_(options.min_tour_scans),
      gap_(options.path_break_gap_s) {}

void TourCutter::Close(int end, std::vector<TourRange>* out) {
  const int count = end - start_;
  if (count > 0 && (count >= min_ || start_ == 0)) out->push_back({start_, count});
  start_ = end;
}

std::vector<TourRange> TourCutter::Add(double stamp) {
  std::vector<TourRange> out;
  if (n_ > start_ && stamp - last_stamp_ > gap_) Close(n_, &out);  // the path ended
  last_stamp_ = stamp;
  ++n_;
  if (n_ - start_ >= tour_) Close(n_, &out);
  return out;
}

std::vector<TourRange> TourCutter::Finish() {
  std::vector<TourRange> out;
  Close(n_, &out);
  return out;
}

std::vector<TourRange> CutTours(const sensor::RoomSession& session,
                                const PipelineOptions& options) {
  TourCutter cutter(options);
  std::vector<TourRange> out;
  for (const auto& scan : session.scans) {
    for (const TourRange& t : cutter.Add(scan.stamp)) out.push_back(t);
  }
  for (const TourRange& t : cutter.Finish()) out.push_back(t);
  return out;
}

std::vector<Pose2> OdometryAtScans(const sensor::RoomSession& session) {
  std::vector<Pose2> out(session.scans.size());
  const auto& odom = session.odometry;
  if (odom.empty()) return out;
  std::size_t k = 0;  // scans and odometry are in stamp order
  for (std::size_t i = 0; i < session.scans.size(); ++i) {
    const double t = session.scans[i].stamp;
    while (k + 1 < odom.size() && odom[k + 1].stamp <= t) ++k;
    if (t <= odom.front().stamp || k + 1 >= odom.size()) {
      out[i] =
          ToPose2(t <= odom.front().stamp ? odom.front().pose : odom[k].pose);
      continue;
    }
    const auto& a = odom[k];
    const auto& b = odom[k + 1];
    const double span = b.stamp - a.stamp;
    const double w =
        span > 0 ? std::clamp((t - a.stamp) / span, 0.0, 1.0) : 0.0;
    out[i] = {a.pose.x + w * (b.pose.x - a.pose.x),
              a.pose.y + w * (b.pose.y - a.pose.y),
              WrapAngle(a.pose.yaw + w * WrapAngle(b.pose.yaw - a.pose.yaw))};
  }
  return out;
}

Result<TourLmvg> BuildTourLmvg(const sensor::RoomSession& session,
                               const std::vector<Pose2>& odometry, int first,
                               int count, const Vocabulary& vocabulary,
                               const PipelineOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  const int n = static_cast<int>(session.scans.size());
  if (first < 0 || count <= 0 || first + count > n ||
      odometry.size() != session.scans.size()) {
    return InvalidArgumentError("pipeline: tour [" + std::to_string(first) +
                                ", " + std::to_string(first + count) +
                                ") outside the session's " + std::to_string(n) +
                                " scans (or odometry size mismatch)");
  }
  auto log = Logger("core");
  LocalMapBuilder builder(&vocabulary, options.local_map);
  Clock::duration parse_time{}, register_time{};
  long long beams = 0, returns = 0;
  for (int i = first; i < first + count; ++i) {
    const ScanView view = ViewOf(session.scans[i]);
    beams += view.size();
    for (int b = 0; b < view.size(); ++b) returns += view.IsReturn(b) ? 1 : 0;
    const auto t0 = Clock::now();
    auto parsed = vocabulary.Parse(view);
    if (!parsed.ok()) {
      return parsed.status().WithContext("session " + session.session_id +
                                         " scan " + std::to_string(i));
    }
    const auto t1 = Clock::now();
    const Status s = builder.AddParsedScan(view, *parsed, odometry[i]);
    if (!s.ok())
      return s.WithContext("session " + session.session_id + " scan " +
                           std::to_string(i));
    const auto t2 = Clock::now();
    parse_time += t1 - t0;
    register_time += t2 - t1;
  }
  TourLmvg tour;
  tour.first_scan = first;
  tour.scans = count;
  tour.beams = beams;
  tour.returns = returns;
  tour.map = builder.Finish();
  const auto t3 = Clock::now();
  RC_ASSIGN_OR_RETURN(tour.graph,
                      lmvg::BuildGraph(tour.map.parts, options.lmvg));
  const auto t4 = Clock::now();
  log->debug(
      "session {} robot {} tour @{} ({} scans): sHoP {:.1f} ms, "
      "registration+merge {:.1f} ms, "
      "{} parts, LMVG {} nodes in {:.1f} ms",
      session.session_id, session.robot_id, first, count, Ms(parse_time),
      Ms(register_time), tour.map.parts.size(), tour.graph.size(), Ms(t4 - t3));
  return tour;
}

Result<std::vector<TourLmvg>> BuildSessionLmvgs(
    const sensor::RoomSession& session, const Vocabulary& vocabulary,
    const PipelineOptions& options, std::vector<std::string>* misses) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (vocabulary.empty())
    return FailedPreconditionError("pipeline: empty part vocabulary");
  for (std::size_t i = 0; i < session.scans.size(); ++i) {
    const Status s = sensor::ValidateLaserScan(session.scans[i]);
    if (!s.ok())
      return s.WithContext("session " + session.session_id + " scan " +
                           std::to_string(i));
  }
  const std::vector<Pose2> odometry = OdometryAtScans(session);
  std::vector<TourLmvg> out;
  if (session.scans.empty() && misses != nullptr) misses->push_back("no scans");
  for (const TourRange& r : CutTours(session, options)) {
    RC_ASSIGN_OR_RETURN(TourLmvg t, BuildTourLmvg(session, odometry, r.first,
                                                  r.count, vocabulary, options));
    const std::string reason = NoLmvgReason(t, options);
    if (!reason.empty()) {
      if (misses != nullptr) misses->push_back(DescribeMiss(t, reason));
      continue;
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::string NoLmvgReason(const TourLmvg& tour, const PipelineOptions& options) {
  const int parts = static_cast<int>(tour.map.parts.size());
  if (parts >= options.min_parts) return "";
  if (tour.scans < options.min_tour_scans) {
    return "too few scans (" + std::to_string(tour.scans) + " < " +
           std::to_string(options.min_tour_scans) + ")";
  }
  if (tour.beams == 0 ||
      static_cast<double>(tour.returns) <
          kMinReturnFraction * static_cast<double>(tour.beams)) {
    const double pct =
        tour.beams == 0 ? 0.0 : 100.0 * tour.returns / tour.beams;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", pct);
    return std::string("too few valid ranges (") + buf + " % of " +
           std::to_string(tour.beams) + " beams returned)";
  }
  if (tour.scans > 1 && 2 * tour.map.seed_fallbacks > tour.scans - 1) {
    return "registration failed (" + std::to_string(tour.map.seed_fallbacks) +
           " of " + std::to_string(tour.scans - 1) +
           " scans fell back to odometry)";
  }
  return "too few parts (" + std::to_string(parts) + " < " +
         std::to_string(options.min_parts) + ")";
}

std::string DescribeMiss(const TourLmvg& tour, const std::string& reason) {
  return "tour @" + std::to_string(tour.first_scan) + " (" +
         std::to_string(tour.scans) + " scans): " + reason;
}

}  // namespace roomcat::laser
