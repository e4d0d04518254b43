#include "client/eval_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "client/eval_summary_command.h"
#include "client/parse_number.h"
#include "client/progress.h"
#include "client/vision_model.h"
#include "core/categorize/trainer.h"
#include "core/common/thread_pool.h"
#include "core/eval/cross_validation.h"
#include "core/eval/features.h"
#include "core/eval/folds.h"
#include "core/eval/fusion_eval.h"
#include "core/eval/laser_variants.h"
#include "core/eval/metrics.h"
#include "core/eval/plots.h"
#include "core/eval/psi_cache.h"
#include "core/eval/report.h"
#include "core/eval/separability.h"
#include "core/learning/minibatch.h"
#include "core/lmvg/lmvg_hash.h"
#include "core/lmvg/shape.h"
#include "core/matching/graph_matcher.h"
#include "core/sim/dataset.h"
#if ROOMCAT_EVAL_BASELINES
#include "core/baselines/room_classifier.h"
#endif

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;
using categorize::DictionaryMethod;
using categorize::Distribution;
using Clock = std::chrono::steady_clock;

constexpr char kUsage[] =
    "usage: roomcat eval --dataset DIR --experiment NAME --out REPORT_DIR\n"
    "                    [--folds room|flat[:K]] [--fold-seed S] [--seed S]\n"
    "                    [--threads N] [--cache-dir DIR]\n"
    "                    [--tour-lengths 100,150,...] [--methods "
    "greedy,ap,mcabe]\n"
    "                    [--vision-methods greedy,ap,mcabe] [--vision-batch-size N]\n"
    "                    [--vision-model builtin|yolo] [--max-images-per-room "
    "N]\n"
    "                    [--inner-folds N] [--no-vision] [--a-priori-variant "
    "V]\n"
    "                    [--variants V1,V2,...] [--laser-vote mean|best]\n"
    "                    [--laser-temperature] [--laser-shape] [--laser-balance]\n"
    "                    [--laser-balance-std-penalty L]\n"
    "       roomcat eval summarize [--out DIR] [--against CONFIG] DRAW...\n"
    "                    several draws together; see roomcat eval summarize --help\n"
    "  Experiments (paper §7, SPEC §11):\n"
    "    tour-length  laser MCABE for each short-tour length (Table 2)\n"
    "    dictionary   greedy / AP / MCABE laser dictionaries (Table 3) and "
    "the\n"
    "                 vision dictionaries of --vision-methods (Table 5;\n"
    "                 default greedy: AP and MCABE are learned once per fold,\n"
    "                 so pair them with few folds, e.g. --folds flat:10)\n"
    "    fusion       laser, vision, fused (Tables 6, 7), the w sweep (Fig. "
    "14),\n"
    "                 w by inner cross-validation, confidence box plots (Fig. "
    "15),\n"
    "                 and the inner-CV answer with a recall balance fitted\n"
    "                 after the pool (not in the paper)\n"
    "    baselines    Mozos-style AdaBoost and HoC + linear SVM (Table 4)\n"
    "    normalization  laser MCABE under each ψ normalisation (product, min)\n"
    "                 with and without the per-category calibration of eq. "
    "(8);\n"
    "                 the a-priori variant (--a-priori-variant, default\n"
    "                 product) and the variant chosen per fold by inner CV\n"
    "                 (tours of the first --tour-lengths value, else 225);\n"
    "                 --variants LIST compares others, e.g. product,product+best\n"
    "    separability  the laser features without dictionary or vote: mean ψ\n"
    "                 between categories and cross-validated 1-nearest\n"
    "                 neighbour on ψ and on LMVG size alone; MCABE with the\n"
    "                 eq. (8) mean vote and the best-exemplar vote, each\n"
    "                 without and with the shape term; shape alone (diagnostic)\n"
    "  Pairwise ψ, LMVGs and vision parts are cached in --cache-dir (default\n"
    "  REPORT_DIR/cache) and reused by every fold and every later run.\n"
    "  --laser-vote best: μ_i of eq. (8) is the best ψ to category i's\n"
    "  exemplars, not the mean (dictionary, tour-length, fusion).\n"
    "  --laser-temperature: laser P = softmax(μ/τ), τ fitted per fold on the\n"
    "  training LMVGs (as vision's), instead of μ_i / Σ μ_j (every laser\n"
    "  experiment).\n"
    "  --laser-shape: each LMVG's distribution times p(shape | c), a Gaussian\n"
    "  per category on its log principal-axis spreads, fitted per fold (not\n"
    "  in the paper; dictionary, tour-length, fusion, normalization).\n"
    "  --laser-balance: each room's laser distribution weighted per category,\n"
    "  p_i ∝ w_i p_i, w fitted per fold to the training rooms' mean recall\n"
    "  (not in the paper; dictionary, tour-length, fusion).\n"
    "  --laser-balance-std-penalty L: with --laser-balance, w maximizes the\n"
    "  training rooms' Msr - L * Std (both in %) instead of their Msr (default\n"
    "  0).\n"
    "  --folds room|flat: one fold per room (the paper) or per flat;\n"
    "  room:K|flat:K: K folds of whole rooms / flats, shuffled with\n"
    "  --fold-seed and dealt round-robin.\n"
    "  --fold-seed S: the shuffle of K folds (default: --seed, which also\n"
    "  seeds MCABE, AP and the inner folds).\n"
    "  --vision-batch-size N: most parts in one batch of vision MCABE's\n"
    "  sequential mini-batch wrapper (default 2000, the service's\n"
    "  learning.batch_size; a batch's affinity cache grows with its square).\n"
    "  --inner-folds N: inner folds per outer fold for the honest w and the\n"
    "  normalization choice (0 = all).\n";

struct Args {
  fs::path dataset, out, cache;
  std::string experiment;
  eval::FoldPlan folds;  // leave-one-room-out unless --folds
  uint64_t seed = 1;
  // The deal of K folds; --seed unless --fold-seed, so that a figure run
  // before --fold-seed existed keeps its folds.
  std::optional<uint64_t> fold_seed;
  uint64_t FoldSeed() const { return fold_seed.value_or(seed); }
  int threads = 2;
  std::vector<int> tour_lengths = {100, 150, 200, 225, 250};
  bool tour_lengths_given = false;  // normalization: the first one, else 225
  std::vector<DictionaryMethod> methods = {
      DictionaryMethod::kGreedy, DictionaryMethod::kAffinityPropagation,
      DictionaryMethod::kMcabe};
  // Vision dictionaries of the dictionary experiment: AP and MCABE are
  // learned once per fold (greedy needs no learning), so they are opt-in.
  std::vector<DictionaryMethod> vision_methods = {DictionaryMethod::kGreedy};
  std::optional<int> vision_batch_size;  // else TrainerOptions' default
  std::string vision_model = "yolo";
  int max_images = 5;
  int inner_folds = 20;
  bool vision = true;
  // The normalization experiment's variant fixed before any run (issue 8),
  // and the variants it compares (empty: product, min, product+cal, min+cal).
  std::string a_priori_variant = "product";
  std::vector<eval::LaserVariant> variants;
  // μ_i of eq. (8) in the dictionary, tour-length and fusion experiments.
  categorize::LaserVote laser_vote = categorize::LaserVote::kMean;
  // softmax(μ/τ) with τ fitted per fold instead of μ_i / Σ μ_j (same).
  bool laser_temperature = false;
  // Multiply each LMVG's distribution by p(shape | c), fitted per fold (same).
  bool laser_shape = false;
  // Per-category weights on the laser distribution fitted per fold to the
  // training rooms' mean recall (dictionary, tour-length, fusion).
  bool laser_balance = false;
  double laser_balance_std_penalty = 0;  // λ of FitRecallBalance
};

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// A comma-separated list, each item read by `parse` (a Result-returning
// parser); false after printing the first item's error.
template <typename T, typename Parse>
bool ParseList(const std::string& list, Parse parse, std::vector<T>* out) {
  out->clear();
  for (const auto& item : Split(list)) {
    auto p = parse(item);
    if (!p.ok()) {
      std::cerr << "roomcat eval: " << p.status().message() << "\n";
      return false;
    }
    out->push_back(*p);
  }
  return true;
}

std::string F2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

int Fail(const Status& s) {
  std::cerr << "roomcat eval: " << s.ToString() << "\n";
  return 1;
}

// Everything the experiments share: rooms, labels, groups, folds.
struct Rooms {
  sim::Dataset dataset;
  std::vector<fs::path> dirs;
  std::vector<std::string> ids;
  std::vector<CategoryId> labels;
  std::vector<int> groups;
  std::vector<eval::Fold> folds;
};

Result<Rooms> LoadRooms(const Args& args, const CategorySet& categories) {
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
  RC_ASSIGN_OR_RETURN(r.groups, eval::GroupsOf(flats, r.labels, args.folds, args.FoldSeed()));
  RC_ASSIGN_OR_RETURN(r.folds, eval::MakeFolds(r.groups));
  return r;
}

eval::StageProgress BarFor(ProgressBar* bar) {
  return [bar](std::string_view stage, int64_t done, int64_t total) {
    bar->Update(total > 0 ? static_cast<double>(done) / total : 1.0,
                std::string(stage) + " " + std::to_string(done) + "/" +
                    std::to_string(total));
  };
}

// LMVGs of every room for one tour length, and their ψ matrix.
struct LaserSet {
  eval::LaserFeatures features;
  std::vector<int> graph_room;
  std::vector<lmvg::Graph> graphs;
  std::unique_ptr<learning::DenseAffinityProvider> psi;
  std::vector<double> score;  // raw matching scores, same layout as ψ
  eval::PsiMatrixReport psi_report;
  std::vector<lmvg::Shape> shapes;  // per graph (lmvg::ShapeOf)
  double seconds = 0;
};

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

Result<LaserSet> BuildLaserSet(const Args& args, const Rooms& rooms,
                               int tour_length,
                               const categorize::TrainerOptions& trainer,
                               ThreadPool* pool) {
  const auto start = Clock::now();
  LaserSet set;
  eval::LaserFeatureOptions lo;
  lo.pipeline = trainer.runtime.pipeline;
  lo.pipeline.local_map.scans_per_map = tour_length;
  lo.vocabulary = trainer.vocabulary;
  lo.vocabulary_scan_stride = trainer.vocabulary_scan_stride;
  {
    ProgressBar bar("LMVGs, tours of " + std::to_string(tour_length) +
                    " scans");
    RC_ASSIGN_OR_RETURN(
        set.features,
        eval::LoadOrBuildLaserFeatures(
            rooms.dirs, lo,
            args.cache / ("lmvgs-" + std::to_string(tour_length) + ".bin"),
            pool, BarFor(&bar)));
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
      eval::Fingerprint(MatchingDescription(trainer.runtime.matching));
  ProgressBar bar("pairwise ψ");
  RC_ASSIGN_OR_RETURN(
      eval::PsiMatrices m,
      eval::PsiMatrix(
          hashes,
          [&](int i, int j) -> Result<eval::PsiValue> {
            RC_ASSIGN_OR_RETURN(matching::MatchResult r,
                                matcher->Match(set.graphs[i], set.graphs[j]));
            return eval::PsiValue{r.psi, r.score};
          },
          args.cache / eval::PsiCacheFileName(fp), fp, {}, pool,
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

// The tour length of a single-length experiment: the first --tour-lengths
// value, else the pipeline's.
int SingleTourLength(const Args& args,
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

eval::LaserData LaserDataOf(const Args& args, const Rooms& rooms, LaserSet& set,
                            int k) {
  eval::LaserData d;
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

Result<eval::VisionData> BuildVisionData(const Args& args, const Rooms& rooms,
                                         int k, std::string* extractor,
                                         ThreadPool* pool) {
  eval::VisionFeatureOptions vo;
  vo.max_images_per_room = args.max_images;
  if (args.vision_model != "yolo" && args.vision_model != "builtin") {
    return InvalidArgumentError(
        "--vision-model must be yolo or builtin, got '" + args.vision_model +
        "'");
  }
  VisionModelArgs vm;
  vm.model = args.vision_model;
  RC_ASSIGN_OR_RETURN(vo.features, ResolveVisionModel(vm));
  ProgressBar bar("vision parts");
  RC_ASSIGN_OR_RETURN(
      eval::VisionFeatures f,
      eval::LoadOrBuildVisionFeatures(
          rooms.dirs, vo,
          args.cache / ("vision-" + args.vision_model + "-" +
                        std::to_string(args.max_images) + ".bin"),
          pool, BarFor(&bar)));
  *extractor = f.extractor;
  eval::VisionData d;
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

// Writes a confusion matrix (markdown in `md`, SVG file) and returns its
// measures.
Result<eval::Measures> Report(const std::vector<Distribution>& rooms,
                              const std::vector<CategoryId>& labels,
                              const CategorySet& categories,
                              const fs::path& svg, const std::string& title,
                              std::ostringstream* md) {
  RC_ASSIGN_OR_RETURN(eval::ConfusionMatrix m,
                      eval::Confusion(rooms, labels, categories.size()));
  RC_ASSIGN_OR_RETURN(eval::Measures ms, eval::ComputeMeasures(m));
  RC_ASSIGN_OR_RETURN(eval::MeasuresInterval ci, eval::BootstrapMeasures(m));
  *md << "**" << title << "** ([svg](" << svg.filename().string() << "))\n\n"
      << eval::ConfusionMarkdown(m, categories) << "\n"
      << eval::MeasuresLine(ms) << "\n\n"
      << eval::IntervalLine(ci) << "\n\n";
  RC_RETURN_IF_ERROR(
      eval::WriteTextFile(svg, eval::ConfusionSvg(m, categories, title)));
  return ms;
}

Status WritePredictions(
    const fs::path& path, const Rooms& rooms, const CategorySet& categories,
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
  return eval::WriteTextFile(path, s.str());
}

// "first 5 images per room", "first image per room".
std::string FirstImages(int n) {
  return n == 1 ? "first image per room" : "first " + std::to_string(n) + " images per room";
}

// The greedy vision dictionary's one pass over all part pairs (half a
// minute for 27 000 parts), behind a progress bar.
Result<eval::VisionNeighbours> VisionNeighboursWithProgress(
    const eval::VisionData& data, const Rooms& rooms, ThreadPool* pool) {
  ProgressBar bar("vision nearest parts");
  auto nn = eval::VisionNeighbours::Compute(
      data, rooms.groups, pool,
      [&](int d, int n) { bar.Update(static_cast<double>(d) / n); });
  if (nn.ok()) bar.Done();
  return nn;
}

std::string Header(const Args& args, const Rooms& rooms,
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
  // RunEvalCommand refuses these options where they do not apply.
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

// ---- experiments ---------------------------------------------------------

int RunDictionary(const Args& args, const Rooms& rooms,
                  const CategorySet& categories,
                  const categorize::TrainerOptions& trainer, ThreadPool* pool) {
  const auto start = Clock::now();
  auto set = BuildLaserSet(args, rooms,
                           trainer.runtime.pipeline.local_map.scans_per_map,
                           trainer, pool);
  if (!set.ok()) return Fail(set.status());
  const eval::LaserData data = LaserDataOf(args, rooms, *set, categories.size());
  std::ostringstream md;
  md << Header(args, rooms,
               "Dictionary selection: greedy / AP / MCABE (paper Tables 3, 5)")
     << set->graphs.size() << " LMVGs (tours of "
     << trainer.runtime.pipeline.local_map.scans_per_map << " scans), "
     << set->psi_report.pairs << " ψ pairs (" << set->psi_report.computed
     << " computed now), "
     << "LMVGs + ψ " << F2(set->seconds) << " s.\n\n## Laser\n\n";
  std::vector<eval::MeasuresRow> rows;
  std::vector<std::vector<Distribution>> runs;
  std::vector<std::string> names;
  for (DictionaryMethod method : args.methods) {
    const auto t = Clock::now();
    ProgressBar bar(std::string("laser ") +
                    categorize::DictionaryMethodName(method) + " folds");
    auto run = eval::LaserCrossValidate(
        data, rooms.folds, method, trainer, pool, [&](int d, int n) {
          bar.Update(static_cast<double>(d) / n,
                     std::to_string(d) + "/" + std::to_string(n));
        });
    if (!run.ok()) return Fail(run.status());
    bar.Done();
    const std::string name = categorize::DictionaryMethodName(method);
    auto ms =
        Report(run->rooms, rooms.labels, categories,
               args.out / ("laser_" + name + ".svg"), "Laser, " + name, &md);
    if (!ms.ok()) return Fail(ms.status());
    rows.push_back({"laser " + name, *ms,
                    F2(static_cast<double>(run->exemplars_total) / run->folds) +
                        " exemplars per fold; " + Elapsed(t)});
    runs.push_back(std::move(run->rooms));
    names.push_back("laser_" + name);
  }
  if (args.vision) {
    std::string extractor;
    auto vdata =
        BuildVisionData(args, rooms, categories.size(), &extractor, pool);
    if (!vdata.ok()) return Fail(vdata.status());
    md << "## Vision (" << extractor << ", " << FirstImages(args.max_images) << ", "
       << vdata->parts.rows() << " parts)\n\n";
    for (DictionaryMethod method : args.vision_methods) {
      const std::string name = categorize::DictionaryMethodName(method);
      const auto t = Clock::now();
      Result<eval::CvRun> run = InternalError("not run");
      std::string learned;
      if (method == DictionaryMethod::kGreedy) {
        auto nn = VisionNeighboursWithProgress(*vdata, rooms, pool);
        if (!nn.ok()) return Fail(nn.status());
        run = eval::VisionCrossValidate(*vdata, *nn, rooms.groups, rooms.folds,
                                        pool);
        learned = "all training parts";
      } else {
        ProgressBar bar("vision " + name + " folds");
        run = eval::VisionDictionaryCrossValidate(
            *vdata, rooms.groups, rooms.folds, method, trainer, pool,
            [&](int d, int n) {
              bar.Update(static_cast<double>(d) / n,
                         std::to_string(d) + "/" + std::to_string(n));
            });
        if (run.ok()) {
          bar.Done();
          learned = F2(static_cast<double>(run->exemplars_total) / run->folds) +
                    " exemplars per fold";
          if (method == DictionaryMethod::kMcabe)
            learned += ", batches of " + std::to_string(trainer.vision_batching.batch_size);
        }
      }
      if (!run.ok()) return Fail(run.status());
      md << "### Vision, " << name << " (" << learned << ")\n\n";
      if (!run->exemplars_per_category.empty()) {
        md << "Exemplars per fold by category:";
        for (int c = 0; c < categories.size(); ++c) {
          md << (c ? ", " : " ") << categories.abbrev(c) << " "
             << F2(static_cast<double>(run->exemplars_per_category[c]) / run->folds);
        }
        md << ".\n\n";
      }
      auto ms = Report(run->rooms, rooms.labels, categories,
                       args.out / ("vision_" + name + ".svg"),
                       "Vision, " + name + " (" + extractor + ")", &md);
      if (!ms.ok()) return Fail(ms.status());
      rows.push_back({"vision " + name, *ms,
                      learned + "; " + std::to_string(vdata->parts.rows()) +
                          " parts; " + Elapsed(t)});
      runs.push_back(std::move(run->rooms));
      names.push_back("vision_" + name);
    }
  }
  md << "## Summary\n\n"
     << eval::MeasuresTable("configuration", rows) << "\nTotal "
     << Elapsed(start) << ".\n";
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t i = 0; i < runs.size(); ++i) pr.emplace_back(names[i], &runs[i]);
  Status s =
      WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (s.ok()) s = eval::WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return Fail(s);
  std::cout << md.str();
  return 0;
}

int RunTourLength(const Args& args, const Rooms& rooms,
                  const CategorySet& categories,
                  const categorize::TrainerOptions& trainer, ThreadPool* pool) {
  const auto start = Clock::now();
  std::ostringstream md;
  md << Header(args, rooms, "Short-tour length (paper Table 2), laser MCABE");
  std::vector<eval::MeasuresRow> rows;
  std::ostringstream matrices;
  std::vector<std::vector<Distribution>> runs;
  std::vector<std::string> names;
  for (int n : args.tour_lengths) {
    auto set = BuildLaserSet(args, rooms, n, trainer, pool);
    if (!set.ok()) return Fail(set.status());
    const eval::LaserData data = LaserDataOf(args, rooms, *set, categories.size());
    ProgressBar bar("MCABE folds, tours of " + std::to_string(n));
    auto run = eval::LaserCrossValidate(
        data, rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
        [&](int d, int t) { bar.Update(static_cast<double>(d) / t); });
    if (!run.ok()) return Fail(run.status());
    bar.Done();
    auto ms = Report(run->rooms, rooms.labels, categories,
                     args.out / ("tour_" + std::to_string(n) + ".svg"),
                     "Laser MCABE, tours of " + std::to_string(n) + " scans",
                     &matrices);
    if (!ms.ok()) return Fail(ms.status());
    rows.push_back({std::to_string(n), *ms,
                    std::to_string(set->graphs.size()) + " LMVGs; " +
                        F2(set->seconds) + " s LMVGs + ψ"});
    runs.push_back(std::move(run->rooms));
    names.push_back("tour_" + std::to_string(n));
  }
  md << eval::MeasuresTable("short tour length", rows) << "\n"
     << matrices.str() << "Total " << Elapsed(start) << ".\n";
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t i = 0; i < runs.size(); ++i) pr.emplace_back(names[i], &runs[i]);
  Status s = WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (s.ok()) s = eval::WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return Fail(s);
  std::cout << md.str();
  return 0;
}

int RunFusion(const Args& args, const Rooms& rooms,
              const CategorySet& categories,
              const categorize::TrainerOptions& trainer, ThreadPool* pool) {
  const auto start = Clock::now();
  const int k = categories.size();
  auto set = BuildLaserSet(args, rooms,
                           trainer.runtime.pipeline.local_map.scans_per_map,
                           trainer, pool);
  if (!set.ok()) return Fail(set.status());
  const eval::LaserData ldata = LaserDataOf(args, rooms, *set, k);
  std::string extractor;
  auto vdata = BuildVisionData(args, rooms, k, &extractor, pool);
  if (!vdata.ok()) return Fail(vdata.status());

  ProgressBar lbar("laser MCABE folds");
  auto laser = eval::LaserCrossValidate(
      ldata, rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
      [&](int d, int n) { lbar.Update(static_cast<double>(d) / n); });
  if (!laser.ok()) return Fail(laser.status());
  lbar.Done();
  auto nn = VisionNeighboursWithProgress(*vdata, rooms, pool);
  if (!nn.ok()) return Fail(nn.status());
  auto vision =
      eval::VisionCrossValidate(*vdata, *nn, rooms.groups, rooms.folds, pool);
  if (!vision.ok()) return Fail(vision.status());

  std::vector<int> all(rooms.ids.size());
  for (size_t r = 0; r < all.size(); ++r) all[r] = static_cast<int>(r);
  eval::FusionWeightOptions wo;
  wo.seed = args.seed;
  wo.max_inner_folds = args.inner_folds;
  auto sweep = eval::SweepWeights(laser->rooms, vision->rooms, rooms.labels,
                                  all, k, wo.step);
  if (!sweep.ok()) return Fail(sweep.status());
  const eval::WeightPoint best = eval::BestWeight(*sweep);

  ProgressBar ibar("inner CV for w");
  auto inner = eval::ChooseWeightsByInnerCv(
      ldata, *vdata, *nn, rooms.groups, rooms.folds, vision->temperature,
      DictionaryMethod::kMcabe, trainer, wo, pool, [&](int d, int n) {
        ibar.Update(static_cast<double>(d) / n,
                    std::to_string(d) + "/" + std::to_string(n));
      });
  if (!inner.ok()) return Fail(inner.status());
  ibar.Done();

  std::vector<double> w_best(all.size(), best.w),
      w_default(all.size(), trainer.laser_weight);
  auto fused_best = eval::FuseAll(laser->rooms, vision->rooms, w_best);
  auto fused_inner =
      eval::FuseAll(laser->rooms, vision->rooms, inner->room_weight);
  auto fused_default = eval::FuseAll(laser->rooms, vision->rooms, w_default);
  if (!fused_best.ok() || !fused_inner.ok() || !fused_default.ok()) {
    return Fail(!fused_best.ok()
                    ? fused_best.status()
                    : (!fused_inner.ok() ? fused_inner.status()
                                         : fused_default.status()));
  }
  // The inner-CV answer reweighted by its fold's fused recall balance.
  std::vector<Distribution> fused_balanced;
  std::vector<double> mean_log_balance(k, 0.0);
  int balanced_rooms = 0;
  for (size_t r = 0; r < fused_inner->size(); ++r) {
    const std::vector<double>& b = inner->room_balance[r];
    if (b.empty()) {
      fused_balanced.push_back((*fused_inner)[r]);
      continue;
    }
    auto d = categorize::ApplyRecallBalance((*fused_inner)[r], b);
    if (!d.ok()) return Fail(d.status());
    fused_balanced.push_back(std::move(*d));
    for (int c = 0; c < k; ++c) mean_log_balance[c] += std::log(b[c]);
    ++balanced_rooms;
  }
  std::string balance_note = "honest: the fused answers' recall balance of the inner CV, per outer "
                             "fold; log w averaged over the test rooms";
  for (int c = 0; c < k; ++c) {
    balance_note += (c ? ", " : " ") + categories.abbrev(c) + " " +
                    F2(balanced_rooms ? mean_log_balance[c] / balanced_rooms : 0.0);
  }
  std::ostringstream md;
  md << Header(args, rooms,
               "Laser, vision and fusion (paper Tables 5-7, Figs. 14, 15)")
     << set->graphs.size() << " LMVGs; vision " << extractor << ", "
     << FirstImages(args.max_images) << ", " << vdata->parts.rows()
     << " parts, greedy vision dictionary (all training parts), τ calibrated "
        "per fold on the "
        "training parts (each without its own room).\n\n";
  std::vector<eval::MeasuresRow> rows;
  auto add = [&](const std::vector<Distribution>& d, const std::string& file,
                 const std::string& title, const std::string& note) -> Status {
    RC_ASSIGN_OR_RETURN(eval::Measures m, Report(d, rooms.labels, categories,
                                                 args.out / file, title, &md));
    rows.push_back({title, m, note});
    return Status::Ok();
  };
  double wmin = 1, wmax = 0, wmean = 0;
  for (double w : inner->fold_weight) {
    wmin = std::min(wmin, w);
    wmax = std::max(wmax, w);
    wmean += w / static_cast<double>(inner->fold_weight.size());
  }
  Status s =
      add(laser->rooms, "fusion_laser.svg", "Laser only (MCABE)", "Table 6");
  if (s.ok())
    s = add(vision->rooms, "fusion_vision.svg", "Vision only (greedy)",
            "Table 5");
  if (s.ok()) {
    s = add(
        *fused_best, "fusion_best_on_test.svg",
        "Fused, w = " + F2(best.w) + " (best on test)",
        "paper's protocol (Table 7): w picked on the test rooms — optimistic");
  }
  if (s.ok()) {
    s = add(*fused_inner, "fusion_inner_cv.svg", "Fused, w by inner CV",
            "honest: w per outer fold from " +
                std::to_string(inner->inner_folds_run) +
                " inner folds in all; w mean " + F2(wmean) + ", range " +
                F2(wmin) + "-" + F2(wmax));
  }
  if (s.ok()) {
    s = add(fused_balanced, "fusion_inner_cv_balanced.svg",
            "Fused, w by inner CV + fused recall balance", balance_note);
  }
  if (s.ok()) {
    s = add(*fused_default, "fusion_default_w.svg",
            "Fused, w = " + F2(trainer.laser_weight) + " (paper's value)",
            "fixed a priori");
  }
  if (!s.ok()) return Fail(s);
  s = eval::WriteTextFile(
      args.out / "fusion_weight_sweep.svg",
      eval::WeightSweepSvg(*sweep, {best.w},
                           "Fusion: Msr and Acc vs laser weight w"));
  std::vector<eval::BoxSeries> box = {{"laser", {}}, {"vision", {}}};
  for (size_t r = 0; r < all.size(); ++r) {
    if (laser->rooms[r].available)
      box[0].values.push_back(laser->rooms[r].p[laser->rooms[r].Map()]);
    if (vision->rooms[r].available)
      box[1].values.push_back(vision->rooms[r].p[vision->rooms[r].Map()]);
  }
  if (s.ok()) {
    s = eval::WriteTextFile(
        args.out / "confidence_boxplot.svg",
        eval::BoxPlotSvg(box, "Confidence of the answer per test room",
                         "probability of the MAP category"));
  }
  md << "## Summary\n\n"
     << eval::MeasuresTable("configuration", rows)
     << "\nWeight sweep: [fusion_weight_sweep.svg](fusion_weight_sweep.svg); "
        "confidences: "
        "[confidence_boxplot.svg](confidence_boxplot.svg).\n\n| w | Msr | Acc "
        "| Std |\n|---|---|---|---|\n";
  for (const auto& p : *sweep) {
    const int pct = static_cast<int>(std::lround(p.w * 100));
    if (pct % 10 == 0 || std::abs(p.w - best.w) < 1e-9 || pct == 88) {
      md << "| " << F2(p.w) << " | " << F2(p.measures.msr) << " | "
         << F2(p.measures.acc) << " | " << F2(p.measures.std) << " |\n";
    }
  }
  md << "\nTotal " << Elapsed(start) << ".\n";
  if (s.ok()) {
    s = WritePredictions(args.out / "predictions.tsv", rooms, categories,
                         {{"laser", &laser->rooms},
                          {"vision", &vision->rooms},
                          {"fused_inner", &*fused_inner},
                          {"fused_inner_balanced", &fused_balanced}});
  }
  if (s.ok()) s = eval::WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return Fail(s);
  std::cout << md.str();
  return 0;
}

int RunBaselines(const Args& args, const Rooms& rooms,
                 const CategorySet& categories, ThreadPool* pool) {
#if ROOMCAT_EVAL_BASELINES
  const auto start = Clock::now();
  std::vector<sim::DatasetRoom> loaded;
  {
    ProgressBar bar("loading rooms");
    for (size_t r = 0; r < rooms.dirs.size(); ++r) {
      auto room = sim::LoadRoom(
          rooms.dirs[r],
          {.images = false, .ground_truth = false, .laser = true});
      if (!room.ok()) return Fail(room.status());
      loaded.push_back(std::move(*room));
      bar.Update(static_cast<double>(r + 1) / rooms.dirs.size());
    }
    bar.Done();
  }
  std::ostringstream md;
  md << Header(args, rooms, "Baselines (paper Table 4)");
  std::vector<eval::MeasuresRow> rows;
  const std::vector<std::string> names = {"mozos-adaboost", "hoc-svm"};
  std::vector<std::vector<Distribution>> outs(
      names.size(), std::vector<Distribution>(
                        rooms.ids.size(),
                        Distribution::Unavailable(categories.size())));
  for (size_t b = 0; b < names.size(); ++b) {
    const std::string& name = names[b];
    std::vector<Distribution>& out = outs[b];
    const auto t = Clock::now();
    ProgressBar bar(name + " folds");
    for (size_t f = 0; f < rooms.folds.size(); ++f) {
      auto clf = baselines::MakeBaseline(name);
      if (!clf.ok()) return Fail(clf.status());
      std::vector<categorize::TrainingRoom> train;
      for (int r : rooms.folds[f].train)
        train.push_back({&loaded[r].session, rooms.labels[r]});
      Status s = (*clf)->Train(train, categories, pool);
      if (!s.ok())
        return Fail(s.WithContext(name + " fold " + std::to_string(f)));
      for (int r : rooms.folds[f].test) {
        auto p = (*clf)->Predict(loaded[r].session);
        if (!p.ok())
          return Fail(p.status().WithContext(name + " room " + rooms.ids[r]));
        out[r] = Distribution{*p, true};
      }
      bar.Update(static_cast<double>(f + 1) / rooms.folds.size());
    }
    bar.Done();
    auto ms = Report(out, rooms.labels, categories,
                     args.out / ("baseline_" + name + ".svg"), name, &md);
    if (!ms.ok()) return Fail(ms.status());
    rows.push_back({name, *ms, Elapsed(t)});
  }
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t b = 0; b < names.size(); ++b) pr.push_back({names[b], &outs[b]});
  Status s =
      WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (!s.ok()) return Fail(s);
  md << "## Summary\n\n"
     << eval::MeasuresTable("baseline", rows) << "\nTotal " << Elapsed(start)
     << ".\n";
  s = eval::WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return Fail(s);
  std::cout << md.str();
  return 0;
#else
  (void)args;
  (void)rooms;
  (void)categories;
  (void)pool;
  return Fail(FailedPreconditionError(
      "baselines not built: this roomcat was built without core/baselines "
      "(target roomcat_core_baselines); rebuild once it exists"));
#endif
}

int RunNormalization(const Args& args, const Rooms& rooms,
                     const CategorySet& categories,
                     const categorize::TrainerOptions& trainer,
                     ThreadPool* pool) {
  const auto start = Clock::now();
  const int k = categories.size();
  // Variants (default: every normalisation, without then with the
  // calibration); inner-CV ties go to the first listed, so the paper's
  // (product, uncalibrated, mean vote) comes first by default.
  std::vector<eval::LaserVariant> variants = args.variants;
  if (variants.empty()) {
    for (bool cal : {false, true}) {
      for (auto norm : {matching::PsiNormalization::kProduct,
                        matching::PsiNormalization::kMinSquared}) {
        variants.push_back({norm, cal});
      }
    }
  }
  int a_priori = -1;
  std::string names_list;
  for (size_t v = 0; v < variants.size(); ++v) {
    if (variants[v].Name() == args.a_priori_variant)
      a_priori = static_cast<int>(v);
    names_list += (v ? ", " : "") + variants[v].Name();
  }
  if (a_priori < 0) {
    return Fail(InvalidArgumentError("--a-priori-variant must be one of " +
                                     names_list + "; got '" +
                                     args.a_priori_variant + "'"));
  }
  const int tour = SingleTourLength(args, trainer);
  auto set = BuildLaserSet(args, rooms, tour, trainer, pool);
  if (!set.ok()) return Fail(set.status());
  const int n = static_cast<int>(set->graphs.size());
  const std::vector<int> nodes = NodeCounts(*set);
  std::vector<std::unique_ptr<learning::DenseAffinityProvider>> providers;
  std::vector<eval::LaserData> data;
  double max_product_diff = 0;
  for (const auto& v : variants) {
    auto m = eval::NormalizedPsi(set->score, nodes, v.normalization);
    if (!m.ok()) return Fail(m.status());
    if (v.normalization == matching::PsiNormalization::kProduct) {
      // Sanity: the cached ψ is the product normalisation of the score.
      std::vector<double> row(n);
      std::vector<learning::ElementId> ids(n);
      for (int j = 0; j < n; ++j) ids[j] = j;
      for (int i = 0; i < n; ++i) {
        Status s = set->psi->Affinities(i, ids, row);
        if (!s.ok()) return Fail(s);
        for (int j = 0; j < n; ++j)
          max_product_diff = std::max(
              max_product_diff, std::abs(row[j] - (*m)[size_t(i) * n + j]));
      }
    }
    auto p = learning::DenseAffinityProvider::Create(n, std::move(*m));
    if (!p.ok()) return Fail(p.status());
    eval::LaserData d = LaserDataOf(args, rooms, *set, k);
    d.psi = p->get();
    d.calibrate_per_category = v.calibrate;
    d.vote = v.vote;
    providers.push_back(std::move(*p));
    data.push_back(d);
  }

  std::ostringstream md;
  md << Header(args, rooms,
               "ψ normalisation and eq. (8) calibration, laser MCABE")
     << n << " LMVGs (tours of " << tour << " scans), " << set->psi_report.pairs
     << " ψ pairs (" << set->psi_report.computed << " computed now), LMVGs + ψ "
     << F2(set->seconds)
     << " s. Every variant is derived from the cached raw scores "
        "x*ᵀ M x* (no graph matched again); the cached ψ differs from the "
        "product normalisation of the score by at most "
     << max_product_diff << ".\n\n"
     << "Variants: product = s/(|G1||G2|) (paper eq. 5), min = "
        "s/min(|G1|,|G2|)²; +cal = μ_i of eq. (8) divided by the mean "
        "within-category "
        "training ψ of category i; +best = μ_i is the best ψ to category i's "
        "exemplars instead of the mean (eq. 8).\n\n";
  std::vector<eval::MeasuresRow> sweep_rows;
  std::vector<std::vector<Distribution>> runs;
  std::vector<std::string> names;
  std::ostringstream matrices;
  for (size_t v = 0; v < variants.size(); ++v) {
    const auto t = Clock::now();
    ProgressBar bar("MCABE folds, " + variants[v].Name());
    auto run = eval::LaserCrossValidate(
        data[v], rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
        [&](int d, int tot) { bar.Update(static_cast<double>(d) / tot); });
    if (!run.ok()) return Fail(run.status());
    bar.Done();
    double map = 0;
    for (const auto& d : run->rooms) {
      if (d.available) map += d.p[d.Map()];
    }
    map /= static_cast<double>(run->rooms.size());
    auto ms = Report(run->rooms, rooms.labels, categories,
                     args.out / ("laser_" + variants[v].Name() + ".svg"),
                     "Laser MCABE, ψ " + variants[v].Name(), &matrices);
    if (!ms.ok()) return Fail(ms.status());
    sweep_rows.push_back(
        {variants[v].Name(), *ms,
         F2(static_cast<double>(run->exemplars_total) / run->folds) +
             " exemplars per fold; mean MAP probability " + F2(map) + "; " +
             Elapsed(t)});
    runs.push_back(std::move(run->rooms));
    names.push_back("laser_" + variants[v].Name());
  }

  const auto t = Clock::now();
  eval::VariantChoiceOptions vo;
  vo.max_inner_folds = args.inner_folds;
  vo.seed = args.seed;
  ProgressBar bar("inner CV over variants");
  auto chosen = eval::CrossValidateWithInnerChoice(
      data, rooms.groups, rooms.folds, DictionaryMethod::kMcabe, trainer, vo,
      pool, [&](int d, int tot) {
        bar.Update(
            static_cast<double>(d) / tot,
            std::to_string(d) + "/" + std::to_string(tot) + " outer folds");
      });
  if (!chosen.ok()) return Fail(chosen.status());
  bar.Done();
  std::ostringstream honest;
  auto inner_ms = Report(
      chosen->rooms, rooms.labels, categories, args.out / "laser_inner_cv.svg",
      "Laser MCABE, variant chosen per fold by inner CV", &honest);
  if (!inner_ms.ok()) return Fail(inner_ms.status());
  std::string counts;
  for (size_t v = 0; v < variants.size(); ++v) {
    if (chosen->times_chosen[v] == 0) continue;
    if (!counts.empty()) counts += ", ";
    counts +=
        variants[v].Name() + " " + std::to_string(chosen->times_chosen[v]);
  }
  std::vector<eval::MeasuresRow> honest_rows = {
      {"a priori: " + variants[a_priori].Name(), sweep_rows[a_priori].measures,
       "fixed before the run"},
      {"inner CV", *inner_ms,
       "chosen (folds): " + counts + "; " +
           std::to_string(chosen->inner_folds_run) + " inner folds; " +
           Elapsed(t)},
  };
  runs.push_back(chosen->rooms);
  names.push_back("laser_inner_cv");
  md << "## Honest figures\n\n"
     << eval::MeasuresTable("choice", honest_rows) << "\n"
     << honest.str() << "## Every variant (a sweep scored on the test rooms: "
     << "not a selection protocol)\n\n"
     << eval::MeasuresTable("variant", sweep_rows) << "\n"
     << matrices.str() << "Total " << Elapsed(start) << ".\n";
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t i = 0; i < runs.size(); ++i) pr.emplace_back(names[i], &runs[i]);
  Status s =
      WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (s.ok()) s = eval::WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return Fail(s);
  std::cout << md.str();
  return 0;
}


// The laser features without dictionary or vote (issue 8): is a category
// already inseparable under ψ, or is it lost by the dictionary and eq. (8)?
int RunSeparability(const Args& args, const Rooms& rooms,
                    const CategorySet& categories,
                    const categorize::TrainerOptions& trainer,
                    ThreadPool* pool) {
  const auto start = Clock::now();
  const int k = categories.size();
  const int tour = SingleTourLength(args, trainer);
  auto set = BuildLaserSet(args, rooms, tour, trainer, pool);
  if (!set.ok()) return Fail(set.status());
  const int n = static_cast<int>(set->graphs.size());
  const std::vector<int> nodes = NodeCounts(*set);
  eval::GraphSimilarity by_psi;
  by_psi.num_categories = k;
  by_psi.room_label = rooms.labels;
  by_psi.graph_room = set->graph_room;
  by_psi.similarity.assign(set->psi->row(0), set->psi->row(0) + size_t(n) * n);
  const std::vector<lmvg::Shape>& shapes = set->shapes;
  eval::GraphSimilarity by_size = by_psi;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      by_size.similarity[size_t(i) * n + j] = -std::abs(nodes[i] - nodes[j]);
  }

  std::ostringstream md;
  md << Header(args, rooms, "Separability of the laser features (diagnostic)")
     << n << " LMVGs (tours of " << tour << " scans), " << set->psi_report.pairs
     << " ψ pairs (" << set->psi_report.computed << " computed now), LMVGs + ψ "
     << F2(set->seconds)
     << " s. No dictionary and no eq. (8) vote: the figures below say how "
        "far apart the categories are under ψ itself.\n\n";
  // LMVG sizes per category.
  md << "## LMVG nodes per category\n\n| category | LMVGs | median nodes | "
        "min | max |\n|---|---|---|---|---|\n";
  for (int c = 0; c < k; ++c) {
    std::vector<int> v;
    for (int g = 0; g < n; ++g)
      if (rooms.labels[set->graph_room[g]] == c) v.push_back(nodes[g]);
    std::sort(v.begin(), v.end());
    md << "| " << categories.abbrev(c) << " | " << v.size() << " | ";
    if (v.empty()) {
      md << "– | – | – |\n";
      continue;
    }
    const double median = v.size() % 2 ? v[v.size() / 2]
                                       : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    md << median << " | " << v.front() << " | " << v.back() << " |\n";
  }
  // LMVG shapes per category.
  md << "\n## LMVG shape per category\n\nSpread (standard deviation, m) of "
        "the wall points along the local map's principal axes; median over "
        "the category's LMVGs.\n\n| category | major | minor | major / minor "
        "|\n|---|---|---|---|\n";
  for (int c = 0; c < k; ++c) {
    std::vector<double> major, minor, ratio;
    for (int g = 0; g < n; ++g) {
      if (rooms.labels[set->graph_room[g]] != c) continue;
      major.push_back(shapes[g].major);
      minor.push_back(shapes[g].minor);
      ratio.push_back(shapes[g].major / shapes[g].minor);
    }
    md << "| " << categories.abbrev(c) << " | ";
    if (major.empty()) {
      md << "– | – | – |\n";
      continue;
    }
    md << F2(Median(major)) << " | " << F2(Median(minor)) << " | "
       << F2(Median(ratio)) << " |\n";
  }
  auto mean = eval::MeanCategorySimilarity(by_psi, rooms.groups);
  if (!mean.ok()) return Fail(mean.status());
  md << "\n## Mean ψ between categories\n\nRow = category of one LMVG, "
        "column = category of the other; pairs of LMVGs from the same "
     << (args.folds.k == 0 ? eval::FoldSchemeName(args.folds.scheme) : "fold")
     << " excluded; the row's largest value in bold. A category whose row "
        "maximum is not on the diagonal is, on average, more like another "
        "category than like itself.\n\n| | ";
  for (int c = 0; c < k; ++c) md << categories.abbrev(c) << " | ";
  md << "\n|---|";
  for (int c = 0; c < k; ++c) md << "---|";
  md << "\n";
  for (int c = 0; c < k; ++c) {
    int best = -1;
    for (int d = 0; d < k; ++d) {
      const double v = (*mean)[size_t(c) * k + d];
      if (!std::isnan(v) && (best < 0 || v > (*mean)[size_t(c) * k + best]))
        best = d;
    }
    md << "| **" << categories.abbrev(c) << "** | ";
    for (int d = 0; d < k; ++d) {
      const double v = (*mean)[size_t(c) * k + d];
      std::ostringstream cell;
      cell.precision(4);
      if (std::isnan(v)) {
        cell << "–";
      } else {
        cell << std::fixed << v;
      }
      md << (d == best ? "**" + cell.str() + "**" : cell.str()) << " | ";
    }
    md << "\n";
  }
  md << "\n## Cross-validated 1-nearest neighbour\n\nEach held-out LMVG takes "
        "the label of its most similar LMVG in the fold's training rooms; the "
        "room votes over its LMVGs.\n\n";
  std::vector<eval::MeasuresRow> rows;
  std::vector<std::vector<Distribution>> runs;
  const std::vector<std::pair<std::string, const eval::GraphSimilarity*>> rules =
      {{"nn_psi", &by_psi}, {"nn_size", &by_size}};
  for (const auto& [name, data] : rules) {
    const auto t = Clock::now();
    auto run = eval::NearestNeighbourCrossValidate(*data, rooms.folds);
    if (!run.ok()) return Fail(run.status());
    const std::string title = name == "nn_psi"
                                  ? "1-NN on ψ"
                                  : "1-NN on LMVG node count alone";
    auto ms = Report(*run, rooms.labels, categories, args.out / (name + ".svg"),
                     title, &md);
    if (!ms.ok()) return Fail(ms.status());
    rows.push_back({title, *ms, Elapsed(t)});
    runs.push_back(std::move(*run));
  }
  {
    const auto t = Clock::now();
    auto run = eval::ShapeOnlyCrossValidate(shapes, set->graph_room,
                                            rooms.labels, k, rooms.folds);
    if (!run.ok()) return Fail(run.status());
    md << "## Shape alone\n\nEach held-out LMVG gets P(c) ∝ p(shape | c), "
          "the shape model fitted on the fold's training LMVGs; the room "
          "votes over its LMVGs.\n\n";
    const std::string title = "shape alone (Gaussian per category)";
    auto ms = Report(*run, rooms.labels, categories,
                     args.out / "shape_only.svg", title, &md);
    if (!ms.ok()) return Fail(ms.status());
    rows.push_back({title, *ms, Elapsed(t)});
    runs.push_back(std::move(*run));
  }
  md << "## MCABE dictionary: eq. (8) mean vote and best-exemplar vote, "
        "without and with the shape term\n\n"
        "The same MCABE dictionary per fold; μ_i is the mean ψ to category "
        "i's exemplars (the paper's eq. 8) or the largest one (as the vision "
        "vote); \"+ shape\" multiplies each LMVG's distribution by p(shape | "
        "c) (naive Bayes)"
     << (args.laser_temperature ? "; P = softmax(μ/τ), τ fitted per fold" : "")
     << ".\n\n";
  for (const bool with_shape : {false, true})
  for (categorize::LaserVote vote :
       {categorize::LaserVote::kMean, categorize::LaserVote::kBest}) {
    const auto t = Clock::now();
    eval::LaserData data = LaserDataOf(args, rooms, *set, k);
    data.vote = vote;
    data.shape = with_shape ? shapes : std::vector<lmvg::Shape>{};
    const std::string name = std::string("mcabe_") +
                             categorize::LaserVoteName(vote) +
                             (with_shape ? "_shape" : "");
    ProgressBar bar("MCABE folds, " + std::string(categorize::LaserVoteName(vote)) +
                    " vote" + (with_shape ? " + shape" : ""));
    auto run = eval::LaserCrossValidate(
        data, rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
        [&](int d, int tot) { bar.Update(static_cast<double>(d) / tot); });
    if (!run.ok()) return Fail(run.status());
    bar.Done();
    const std::string title =
        std::string("MCABE, ") + categorize::LaserVoteName(vote) + " vote" +
        (args.laser_temperature ? " + τ" : "") +
        (with_shape ? " + shape"
                    : (vote == categorize::LaserVote::kMean &&
                               !args.laser_temperature
                           ? " (paper)"
                           : ""));
    auto ms = Report(run->rooms, rooms.labels, categories,
                     args.out / (name + ".svg"), title, &md);
    if (!ms.ok()) return Fail(ms.status());
    rows.push_back({title, *ms,
                    F2(static_cast<double>(run->exemplars_total) / run->folds) +
                        " exemplars per fold; " + Elapsed(t)});
    runs.push_back(std::move(run->rooms));
  }
  md << "## Summary\n\n"
     << eval::MeasuresTable("rule", rows) << "\nTotal " << Elapsed(start)
     << ".\n";
  Status s = WritePredictions(args.out / "predictions.tsv", rooms, categories,
                              {{"nn_psi", &runs[0]},
                               {"nn_size", &runs[1]},
                               {"shape_only", &runs[2]},
                               {"mcabe_mean", &runs[3]},
                               {"mcabe_best", &runs[4]},
                               {"mcabe_mean_shape", &runs[5]},
                               {"mcabe_best_shape", &runs[6]}});
  if (s.ok()) s = eval::WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return Fail(s);
  std::cout << md.str();
  return 0;
}
}  // namespace

int RunEvalCommand(const std::vector<std::string>& argv) {
  if (!argv.empty() && argv[0] == "summarize") {
    return RunEvalSummarizeCommand(
        std::vector<std::string>(argv.begin() + 1, argv.end()));
  }
  Args args;
  bool laser_vote_given = false;
  bool std_penalty_given = false;
  bool vision_methods_given = false;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--no-vision") {
      args.vision = false;
      continue;
    }
    if (a == "--laser-temperature") {
      args.laser_temperature = true;
      continue;
    }
    if (a == "--laser-shape") {
      args.laser_shape = true;
      continue;
    }
    if (a == "--laser-balance") {
      args.laser_balance = true;
      continue;
    }
    if (i + 1 >= argv.size()) {
      std::cerr << "roomcat eval: " << a << " needs a value\n" << kUsage;
      return 2;
    }
    const std::string v = argv[++i];
    long n = 0;
    if (a == "--dataset") {
      args.dataset = v;
    } else if (a == "--out") {
      args.out = v;
    } else if (a == "--cache-dir") {
      args.cache = v;
    } else if (a == "--experiment") {
      args.experiment = v;
    } else if (a == "--folds") {
      auto s = eval::ParseFoldPlan(v);
      if (!s.ok()) {
        std::cerr << "roomcat eval: " << s.status().message() << "\n";
        return 2;
      }
      args.folds = *s;
    } else if (a == "--seed" && ParseNumber(v, &n) && n >= 0) {
      args.seed = static_cast<uint64_t>(n);
    } else if (a == "--vision-batch-size" && ParseNumber(v, &n) && n >= 1 &&
               n <= std::numeric_limits<int>::max()) {
      args.vision_batch_size = static_cast<int>(n);
    } else if (a == "--fold-seed" && ParseNumber(v, &n) && n >= 0) {
      args.fold_seed = static_cast<uint64_t>(n);
    } else if (a == "--threads" && ParseNumber(v, &n) && n >= 1) {
      args.threads = static_cast<int>(n);
    } else if (a == "--max-images-per-room" && ParseNumber(v, &n) && n >= 1) {
      args.max_images = static_cast<int>(n);
    } else if (a == "--inner-folds" && ParseNumber(v, &n) && n >= 0) {
      args.inner_folds = static_cast<int>(n);
    } else if (a == "--laser-balance-std-penalty" &&
               ParseNumber(v, &args.laser_balance_std_penalty) &&
               args.laser_balance_std_penalty >= 0) {
      std_penalty_given = true;
    } else if (a == "--vision-model") {
      args.vision_model = v;
    } else if (a == "--a-priori-variant") {
      args.a_priori_variant = v;
    } else if (a == "--laser-vote") {
      auto p = categorize::ParseLaserVote(v);
      if (!p.ok()) {
        std::cerr << "roomcat eval: --laser-vote: " << p.status().message()
                  << "\n";
        return 2;
      }
      args.laser_vote = *p;
      laser_vote_given = true;
    } else if (a == "--variants") {
      if (!ParseList(v, eval::ParseLaserVariant, &args.variants)) return 2;
      if (args.variants.empty()) {
        std::cerr << "roomcat eval: --variants needs at least one variant\n";
        return 2;
      }
    } else if (a == "--tour-lengths") {
      args.tour_lengths.clear();
      args.tour_lengths_given = true;
      for (const auto& t : Split(v)) {
        if (!ParseNumber(t, &n) || n < 10) {
          std::cerr << "roomcat eval: bad tour length '" << t << "'\n";
          return 2;
        }
        args.tour_lengths.push_back(static_cast<int>(n));
      }
    } else if (a == "--methods") {
      if (!ParseList(v, categorize::ParseDictionaryMethod, &args.methods))
        return 2;
    } else if (a == "--vision-methods") {
      if (!ParseList(v, categorize::ParseDictionaryMethod, &args.vision_methods))
        return 2;
      if (args.vision_methods.empty()) {
        std::cerr << "roomcat eval: --vision-methods needs at least one of greedy, ap, mcabe\n";
        return 2;
      }
      vision_methods_given = true;
    } else {
      std::cerr << "roomcat eval: bad argument '" << a << " " << v << "'\n"
                << kUsage;
      return 2;
    }
  }
  if (args.dataset.empty() || args.out.empty() || args.experiment.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  if (args.cache.empty()) args.cache = args.out / "cache";
  const std::vector<std::string> known = {"tour-length", "dictionary", "fusion",
                                          "baselines", "normalization",
                                          "separability"};
  if (std::find(known.begin(), known.end(), args.experiment) == known.end()) {
    std::cerr << "roomcat eval: unknown experiment '" << args.experiment
              << "' (tour-length, dictionary, fusion, baselines, "
                 "normalization, separability)\n";
    return 2;
  }
  // Options that an experiment would ignore are refused, not dropped.
  const auto refuse = [&](const std::string& option, const std::string& why) {
    std::cerr << "roomcat eval: " << option << " does not apply to --experiment "
              << args.experiment << " (" << why << ")\n";
    return 2;
  };
  const std::string& x = args.experiment;
  if (args.fold_seed && args.folds.k == 0) {
    std::cerr << "roomcat eval: --fold-seed needs K folds (--folds room:K or flat:K); "
                 "one fold per room or flat has nothing to shuffle\n";
    return 2;
  }
  if (x == "baselines" && (laser_vote_given || args.laser_temperature || args.laser_shape)) {
    return refuse(laser_vote_given ? "--laser-vote"
                  : args.laser_temperature ? "--laser-temperature"
                                           : "--laser-shape",
                  "the baselines have no eq. (8) vote");
  }
  if (laser_vote_given && x == "normalization")
    return refuse("--laser-vote", "its votes come from --variants, e.g. product+best");
  if (laser_vote_given && x == "separability")
    return refuse("--laser-vote", "it reports both votes");
  if (args.laser_balance && x != "dictionary" && x != "tour-length" && x != "fusion")
    return refuse("--laser-balance", "it applies to dictionary, tour-length and fusion");
  if (std_penalty_given && !args.laser_balance) {
    std::cerr << "roomcat eval: --laser-balance-std-penalty needs --laser-balance\n";
    return 2;
  }
  if (args.laser_shape && x == "separability")
    return refuse("--laser-shape", "it reports both, without and with the shape term");
  if (!args.variants.empty() && x != "normalization")
    return refuse("--variants", "only the normalization experiment compares variants");
  if (vision_methods_given && x != "dictionary")
    return refuse("--vision-methods", "only the dictionary experiment compares vision dictionaries");
  const bool vision_mcabe =
      std::find(args.vision_methods.begin(), args.vision_methods.end(),
                DictionaryMethod::kMcabe) != args.vision_methods.end();
  if (args.vision_batch_size && !(x == "dictionary" && vision_mcabe)) {
    std::cerr << "roomcat eval: --vision-batch-size needs --experiment dictionary with "
                 "--vision-methods including mcabe (only vision MCABE is batched)\n";
    return 2;
  }
  if (args.vision_batch_size) {
    learning::MiniBatchOptions batching;
    batching.batch_size = *args.vision_batch_size;
    Status v = batching.Validate();
    const int k = CategorySet::Default().size();
    if (v.ok() && batching.batch_size < k) {
      v = InvalidArgumentError("a batch must hold a part of each of the " + std::to_string(k) +
                               " categories");
    }
    if (!v.ok()) {
      std::cerr << "roomcat eval: --vision-batch-size " << batching.batch_size << ": "
                << v.message() << "\n";
      return 2;
    }
  }
  if (vision_methods_given && !args.vision) {
    std::cerr << "roomcat eval: --vision-methods and --no-vision contradict each other\n";
    return 2;
  }
  const CategorySet& categories = CategorySet::Default();
  auto rooms = LoadRooms(args, categories);
  if (!rooms.ok()) return Fail(rooms.status());
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec)
    return Fail(InternalError("cannot create " + args.out.string() + ": " +
                              ec.message()));
  // The calling thread works too: threads - 1 pool workers.
  ThreadPool pool({.num_threads = std::max(1, args.threads - 1)});
  categorize::TrainerOptions trainer;
  trainer.laser_mcabe.seed = args.seed;
  trainer.ap.seed = args.seed;
  trainer.vision_batching.seed = args.seed;
  trainer.vision_batching.mcabe.seed = args.seed;
  if (args.vision_batch_size) trainer.vision_batching.batch_size = *args.vision_batch_size;
  if (args.experiment == "dictionary")
    return RunDictionary(args, *rooms, categories, trainer, &pool);
  if (args.experiment == "tour-length")
    return RunTourLength(args, *rooms, categories, trainer, &pool);
  if (args.experiment == "fusion")
    return RunFusion(args, *rooms, categories, trainer, &pool);
  if (args.experiment == "normalization")
    return RunNormalization(args, *rooms, categories, trainer, &pool);
  if (args.experiment == "separability")
    return RunSeparability(args, *rooms, categories, trainer, &pool);
  return RunBaselines(args, *rooms, categories, &pool);
}

}  // namespace roomcat::client
