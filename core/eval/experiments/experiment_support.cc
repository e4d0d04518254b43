#include "core/eval/experiments/experiment_support.h"

#include <algorithm>
#include <cstdio>

#include "core/eval/plots.h"
#include "core/eval/report.h"
#include "core/lmvg/lmvg_hash.h"
#include "core/matching/graph_matcher.h"

namespace roomcat::eval {

Progress::Progress(const ExperimentContext& ctx, std::string label)
    : reporter_(ctx.hooks.progress ? ctx.hooks.progress(std::move(label)) : nullptr) {}

void Progress::Update(double fraction, std::string_view detail) {
  if (reporter_) reporter_->Update(fraction, detail);
}

void Progress::Done(std::string_view detail) {
  if (reporter_) reporter_->Done(detail);
}

std::string F2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}


Result<Rooms> LoadRooms(const ExperimentOptions& args, const CategorySet& categories) {
  Rooms r;
  RC_ASSIGN_OR_RETURN(r.dataset, sim::LoadDataset(args.dataset));
  std::vector<std::string> flats;
  for (int i = 0; i < r.dataset.manifest.rooms_size(); ++i) {
    const auto& e = r.dataset.manifest.rooms(i);
    RC_ASSIGN_OR_RETURN(CategoryId c, categories.Find(e.category()));
    r.dirs.push_back(r.dataset.room_dirs[i]);
    r.ids.push_back(e.room_id());
    r.labels.push_back(c);
    flats.push_back(e.flat_id());
  }
  RC_ASSIGN_OR_RETURN(r.groups, GroupsOf(flats, r.labels, args.folds, args.FoldSeed()));
  RC_ASSIGN_OR_RETURN(r.folds, MakeFolds(r.groups));
  return r;
}

StageProgress ProgressOf(Progress* bar) {
  return [bar](std::string_view stage, int64_t done, int64_t total) {
    bar->Update(total > 0 ? static_cast<double>(done) / total : 1.0,
                std::string(stage) + " " + std::to_string(done) + "/" +
                    std::to_string(total));
  };
}


namespace {

std::string MatchingDescription(const matching::MatchingOptions& m) {
  std::ostringstream s;
  s.precision(17);
  s << "fast-v1 eta=" << m.sigma_eta << " d=" << m.sigma_d
    << " a=" << m.sigma_alpha << " merge=" << m.merge_radius
    << " pit=" << m.power_max_iterations << " ptol=" << m.power_tolerance
    << " iit=" << m.ipfp_max_iterations << " itol=" << m.ipfp_tolerance
    << " prune=" << static_cast<int>(m.pruning.mode)
    << " k=" << m.pruning.candidates_per_node
    << " exact=" << m.pruning.max_exact_table_entries;
  // Appended only when not the default, so the default's file name (and
  // its cache) stays that of earlier runs.
  if (m.psi_normalization != matching::PsiNormalization::kProduct)
    s << " norm=" << matching::PsiNormalizationName(m.psi_normalization);
  return s.str();
}

}  // namespace

Result<LaserSet> BuildLaserSet(const ExperimentContext& ctx, int tour_length) {
  const ExperimentOptions& args = ctx.args;
  const Rooms& rooms = ctx.rooms;
  const categorize::TrainerOptions& trainer = ctx.trainer;
  ThreadPool* pool = ctx.pool;
  const auto start = Clock::now();
  LaserSet set;
  LaserFeatureOptions lo;
  lo.pipeline = trainer.runtime.pipeline;
  lo.pipeline.local_map.scans_per_map = tour_length;
  lo.vocabulary = trainer.vocabulary;
  lo.vocabulary_scan_stride = trainer.vocabulary_scan_stride;
  {
    Progress bar(ctx, "LMVGs, tours of " + std::to_string(tour_length) +
                    " scans");
    RC_ASSIGN_OR_RETURN(
        set.features,
        LoadOrBuildLaserFeatures(
            rooms.dirs, lo,
            args.cache / ("lmvgs-" + std::to_string(tour_length) + ".bin"),
            pool, ProgressOf(&bar)));
    for (size_t r = 0; r < set.features.rooms.size(); ++r) {
      for (const auto& g : set.features.rooms[r]) {
        set.graphs.push_back(g);
        set.graph_room.push_back(static_cast<int>(r));
      }
    }
    bar.Done(std::to_string(set.graphs.size()) + " LMVGs");
  }
  for (size_t g = 0; g < set.graphs.size(); ++g) {
    auto shape = lmvg::ShapeOf(set.graphs[g]);
    if (!shape.ok()) {
      return shape.status().WithContext("LMVG " + std::to_string(g) + " of room " +
                                        rooms.ids[set.graph_room[g]]);
    }
    set.shapes.push_back(*shape);
  }
  RC_ASSIGN_OR_RETURN(auto matcher,
                      matching::MakeFastMatcher(trainer.runtime.matching));
  std::vector<uint64_t> hashes;
  for (const auto& g : set.graphs) hashes.push_back(lmvg::ContentHash(g));
  const uint64_t fp =
      Fingerprint(MatchingDescription(trainer.runtime.matching));
  Progress bar(ctx, "pairwise ψ");
  RC_ASSIGN_OR_RETURN(
      PsiMatrices m,
      PsiMatrix(
          hashes,
          [&](int i, int j) -> Result<PsiValue> {
            RC_ASSIGN_OR_RETURN(matching::MatchResult r,
                                matcher->Match(set.graphs[i], set.graphs[j]));
            return PsiValue{r.psi, r.score};
          },
          args.cache / PsiCacheFileName(fp), fp, {}, pool,
          [&](int64_t done, int64_t total) {
            bar.Update(
                static_cast<double>(done) / total,
                std::to_string(done) + "/" + std::to_string(total) + " pairs");
          },
          &set.psi_report));
  bar.Done(std::to_string(set.psi_report.pairs) + " pairs (" +
           std::to_string(set.psi_report.from_file) + " from the cache, " +
           std::to_string(set.psi_report.computed) + " computed" +
           (set.psi_report.load.stale_version
                ? "; an older cache format was recomputed"
                : "") +
           ")");
  set.score = std::move(m.score);
  RC_ASSIGN_OR_RETURN(
      set.psi, learning::DenseAffinityProvider::Create(
                   static_cast<int>(set.graphs.size()), std::move(m.psi)));
  set.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return set;
}

int SingleTourLength(const ExperimentOptions& args,
                     const categorize::TrainerOptions& trainer) {
  return args.tour_lengths_given
             ? args.tour_lengths.front()
             : trainer.runtime.pipeline.local_map.scans_per_map;
}

std::vector<int> NodeCounts(const LaserSet& set) {
  std::vector<int> nodes;
  for (const auto& g : set.graphs) nodes.push_back(g.size());
  return nodes;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

LaserData LaserDataOf(const ExperimentContext& ctx, LaserSet& set) {
  const ExperimentOptions& args = ctx.args;
  const Rooms& rooms = ctx.rooms;
  const int k = ctx.categories.size();
  LaserData d;
  d.vote = args.laser_vote;
  d.calibrate_temperature = args.laser_temperature;
  if (args.laser_shape) d.shape = set.shapes;
  d.balance_recall = args.laser_balance;
  d.balance_std_penalty = args.laser_balance_std_penalty;
  d.room_group = rooms.groups;
  d.num_categories = k;
  d.room_label = rooms.labels;
  d.graph_room = set.graph_room;
  d.psi = set.psi.get();
  return d;
}

Result<VisionData> BuildVisionData(const ExperimentContext& ctx, std::string* extractor) {
  const ExperimentOptions& args = ctx.args;
  const Rooms& rooms = ctx.rooms;
  const int k = ctx.categories.size();
  ThreadPool* pool = ctx.pool;
  VisionFeatureOptions vo;
  vo.max_images_per_room = args.max_images;
  if (args.vision_model != "yolo" && args.vision_model != "builtin") {
    return InvalidArgumentError(
        "--vision-model must be yolo or builtin, got '" + args.vision_model +
        "'");
  }
  if (!ctx.hooks.resolve_vision_model) {
    return FailedPreconditionError("no vision model lookup given (ExperimentHooks)");
  }
  RC_ASSIGN_OR_RETURN(vo.features, ctx.hooks.resolve_vision_model(args.vision_model));
  Progress bar(ctx, "vision parts");
  RC_ASSIGN_OR_RETURN(
      VisionFeatures f,
      LoadOrBuildVisionFeatures(
          rooms.dirs, vo,
          args.cache / ("vision-" + args.vision_model + "-" +
                        std::to_string(args.max_images) + ".bin"),
          pool, ProgressOf(&bar)));
  *extractor = f.extractor;
  VisionData d;
  d.num_categories = k;
  d.room_label = rooms.labels;
  int64_t parts = 0;
  int dim = 0;
  for (const auto& images : f.rooms) {
    for (const auto& m : images) {
      parts += m.rows();
      if (m.rows() > 0) dim = static_cast<int>(m.cols());
    }
  }
  d.parts.resize(parts, dim);
  int64_t row = 0;
  int image = 0;
  for (size_t r = 0; r < f.rooms.size(); ++r) {
    for (const auto& m : f.rooms[r]) {
      if (m.rows() > 0) d.parts.middleRows(row, m.rows()) = m;
      for (int i = 0; i < m.rows(); ++i) {
        d.part_room.push_back(static_cast<int>(r));
        d.part_image.push_back(image);
      }
      row += m.rows();
      d.image_room.push_back(static_cast<int>(r));
      ++image;
    }
  }
  bar.Done(std::to_string(image) + " images, " + std::to_string(parts) +
           " parts (" + f.extractor + ")");
  return d;
}

Result<Measures> Report(const std::vector<Distribution>& rooms,
                              const std::vector<CategoryId>& labels,
                              const CategorySet& categories,
                              const std::filesystem::path& svg, const std::string& title,
                              std::ostringstream* md) {
  RC_ASSIGN_OR_RETURN(ConfusionMatrix m,
                      Confusion(rooms, labels, categories.size()));
  RC_ASSIGN_OR_RETURN(Measures ms, ComputeMeasures(m));
  RC_ASSIGN_OR_RETURN(MeasuresInterval ci, BootstrapMeasures(m));
  *md << "**" << title << "** ([svg](" << svg.filename().string() << "))\n\n"
      << ConfusionMarkdown(m, categories) << "\n"
      << MeasuresLine(ms) << "\n\n"
      << IntervalLine(ci) << "\n\n";
  RC_RETURN_IF_ERROR(
      WriteTextFile(svg, ConfusionSvg(m, categories, title)));
  return ms;
}

Status WritePredictions(
    const std::filesystem::path& path, const Rooms& rooms, const CategorySet& categories,
    const std::vector<std::pair<std::string, const std::vector<Distribution>*>>&
        runs) {
  std::ostringstream s;
  s << "room\tflat_group\ttruth";
  for (const auto& [name, _] : runs) {
    s << "\t" << name << "_map";
    for (int c = 0; c < categories.size(); ++c)
      s << "\t" << name << "_" << categories.abbrev(c);
  }
  s << "\n";
  for (size_t r = 0; r < rooms.ids.size(); ++r) {
    s << rooms.ids[r] << "\t" << rooms.groups[r] << "\t"
      << categories.abbrev(rooms.labels[r]);
    for (const auto& [name, d] : runs) {
      const Distribution& x = (*d)[r];
      s << "\t" << (x.available ? categories.abbrev(x.Map()) : "-");
      for (int c = 0; c < categories.size(); ++c)
        s << "\t" << (x.available ? F2(x.p[c]) : "-");
    }
    s << "\n";
  }
  return WriteTextFile(path, s.str());
}

std::string FirstImages(int n) {
  return n == 1 ? "first image per room" : "first " + std::to_string(n) + " images per room";
}

Result<VisionNeighbours> VisionNeighboursWithProgress(const ExperimentContext& ctx,
                                                      const VisionData& data) {
  Progress bar(ctx, "vision nearest parts");
  auto nn = VisionNeighbours::Compute(
      data, ctx.rooms.groups, ctx.pool,
      [&](int d, int n) { bar.Update(static_cast<double>(d) / n); });
  if (nn.ok()) bar.Done();
  return nn;
}

std::string Header(const ExperimentOptions& args, const Rooms& rooms,
                   const std::string& title) {
  std::ostringstream s;
  s << "# " << title << "\n\n"
    << "Dataset `" << args.dataset.string() << "` (preset "
    << rooms.dataset.manifest.preset() << ", seed "
    << rooms.dataset.manifest.seed() << ", " << rooms.ids.size() << " rooms); "
    << args.folds.Describe(args.FoldSeed())
    // K folds name their count already; one fold per unit does not.
    << (args.folds.k == 0 ? ", " + std::to_string(rooms.folds.size()) + " folds" : "")
    << "; seed " << args.seed << "; "
    << args.threads << " threads.\n\n"
    << "The laser part vocabulary is learned once from every room's scans "
       "(label-free, "
       "every 5th scan), so that all folds share one set of LMVGs and one ψ "
       "matrix.\n\n";
  // ExperimentOptions::Validate refuses these options where they do not apply.
  if (args.laser_vote != categorize::LaserVote::kMean) {
    s << "Laser vote: **" << categorize::LaserVoteName(args.laser_vote)
      << "** (μ_i = the best ψ to category i's exemplars, not eq. (8)'s "
         "mean).\n\n";
  }
  if (args.laser_temperature) {
    s << "Laser distributions: **softmax(μ/τ)**, τ fitted per fold on the "
         "training LMVGs (each without its own room's exemplars), not eq. "
         "(8)'s μ_i / Σ μ_j.\n\n";
  }
  if (args.laser_balance) {
    s << "Laser recall balance: each room's laser distribution is weighted "
         "per category (p_i ∝ w_i p_i), w fitted per fold on the training "
         "rooms (each without its own room's exemplars) to maximize their "
         "mean recall";
    if (args.laser_balance_std_penalty > 0)
      s << " minus " << args.laser_balance_std_penalty << " × the Std of their recalls";
    s << " (not in the paper).\n\n";
  }
  if (args.laser_shape) {
    s << "Laser shape term: each LMVG's distribution is multiplied by **p(shape "
         "| c)**, a Gaussian per category on the log principal-axis spreads of "
         "its wall points, fitted per fold on the training LMVGs (not in the "
         "paper).\n\n";
  }
  return s.str();
}

std::string Elapsed(Clock::time_point start) {
  return F2(std::chrono::duration<double>(Clock::now() - start).count()) + " s";
}

}  // namespace roomcat::eval
