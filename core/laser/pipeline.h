#ifndef ROOMCAT_CORE_LASER_PIPELINE_H_
#define ROOMCAT_CORE_LASER_PIPELINE_H_

// The laser modality end to end (paper Fig. 3): a room session (scans and
// odometry) is cut into short tours of N scans; each tour becomes a local
// map (sHoP parsing + scan-to-map registration, SPEC §4–5) and then an LMVG
// (SPEC §6). Per-stage timings go to the "core" logger at debug level.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/laser/local_map.h"
#include "core/laser/pose2.h"
#include "core/laser/vocabulary.h"
#include "core/lmvg/builder.h"
#include "core/lmvg/lmvg.h"
#include "core/sensor/sensor_types.h"

namespace roomcat::laser {

struct PipelineOptions {
  LocalMapOptions local_map;  // tour length N and registration (SPEC §5)
  lmvg::BuilderOptions lmvg;  // node down-sampling and visibility (SPEC §6)
  int min_tour_scans = 20;    // a trailing tour shorter than this is dropped
  int min_parts = 3;          // a local map with fewer parts gives no LMVG
  // A gap between consecutive scan stamps longer than this ends the robot's
  // path: the next scan starts a new tour (docs/spec.md §5.1).
  double path_break_gap_s = 2.0;
  Status Validate() const;
};

// Where a session's scans are cut into short tours (docs/spec.md §5.1): a
// tour ends after local_map.scans_per_map scans, or where the robot's path
// ends (a stamp gap over path_break_gap_s; dataset rooms put 10 s between
// their tours, whose odometry restarts at the origin); a piece shorter than
// min_tour_scans is dropped unless it is the session's first. The one rule
// of the streaming session, Categorize and the evaluation: scans are fed as
// they arrive, and each call returns the tours it completed.
struct TourRange {
  int first = 0;
  int count = 0;
};
class TourCutter {
 public:
  explicit TourCutter(const PipelineOptions& options);
  // Scan number scans_seen() arrives with `stamp`; returns the tours that are
  // complete now (at most two: the path that ended before it, none or the
  // tour it fills).
  std::vector<TourRange> Add(double stamp);
  // The session ended: the last, partial tour if it is kept.
  std::vector<TourRange> Finish();
  int scans_seen() const { return n_; }

 private:
  void Close(int end, std::vector<TourRange>* out);
  int tour_, min_;
  double gap_;
  int n_ = 0, start_ = 0;
  double last_stamp_ = 0;
};

// Every tour of a recorded session, as TourCutter cuts them.
std::vector<TourRange> CutTours(const sensor::RoomSession& session,
                                const PipelineOptions& options);

struct TourLmvg {
  int first_scan = 0;  // index into the session's scans
  int scans = 0;
  lmvg::Graph graph;
  LocalMap map;  // the local map the graph was built from
  long long beams = 0;    // beams of the tour's scans
  long long returns = 0;  // of them, returns (ScanView::IsReturn)
};

// docs/spec.md §5.2: why a tour gives no LMVG, or "" when it gives one (at
// least options.min_parts parts). The first that applies of: too few scans
// (fewer than min_tour_scans), too few valid ranges (under
// kMinReturnFraction of the beams returned), registration failed (more than
// half of the scans after the first fell back to odometry), too few parts.
inline constexpr double kMinReturnFraction = 0.2;
std::string NoLmvgReason(const TourLmvg& tour, const PipelineOptions& options);

// Odometry pose at each scan's stamp, linearly interpolated (yaw on the
// circle) and clamped at the ends. With no odometry every pose is the origin
// (registration then runs unseeded, from the previous scan's pose).
std::vector<Pose2> OdometryAtScans(const sensor::RoomSession& session);

// The LMVGs of a session, one per short tour, in tour order. Tours that give
// none are skipped; when `misses` is given, each adds "tour @FIRST (N
// scans): REASON" to it (NoLmvgReason), and a session with no scan adds
// "no scans".
Result<std::vector<TourLmvg>> BuildSessionLmvgs(
    const sensor::RoomSession& session, const Vocabulary& vocabulary,
    const PipelineOptions& options = {},
    std::vector<std::string>* misses = nullptr);

// "tour @FIRST (N scans): REASON", the form of `misses` above.
std::string DescribeMiss(const TourLmvg& tour, const std::string& reason);

// One tour: scans[first, first + count) with their odometry poses.
Result<TourLmvg> BuildTourLmvg(const sensor::RoomSession& session,
                               const std::vector<Pose2>& odometry, int first,
                               int count, const Vocabulary& vocabulary,
                               const PipelineOptions& options);

}  // namespace roomcat::laser

#endif  // ROOMCAT_CORE_LASER_PIPELINE_H_
