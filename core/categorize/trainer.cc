#include "core/categorize/trainer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <string_view>

#include "core/categorize/recall_balance.h"
#include "core/common/logging.h"
#include "core/common/options.h"
#include "core/laser/scan_view.h"
#include "core/learning/affinity_provider.h"
#include "core/learning/category_members.h"
#include "core/learning/greedy.h"
#include "core/learning/seeded_random.h"
#include "core/vision/sensor_image_adapter.h"

namespace roomcat::categorize {
namespace {

// Greedy beyond `max_size`: each category keeps its share of the bound
// (at least one element), drawn by a shuffle seeded per category (the
// project's own generator: the same draw with any standard library), in
// element order (docs/spec.md §9.1).
learning::CategoryMembers BoundGreedy(learning::CategoryMembers all, int max_size,
                                      uint64_t seed) {
  const int total = all.total();
  if (total <= max_size) return all;
  for (std::size_t c = 0; c < all.members.size(); ++c) {
    auto& m = all.members[c];
    if (m.empty()) continue;
    const auto keep = static_cast<std::size_t>(std::max<int64_t>(
        1, static_cast<int64_t>(m.size()) * max_size / total));
    learning::SplitMix64 rng(learning::DeriveSeed(seed, c + 1, 1));
    learning::SeededShuffle(m, rng);
    m.resize(std::min(m.size(), keep));
    std::sort(m.begin(), m.end());
  }
  return all;
}

}  // namespace

Result<learning::CategoryMembers> SelectDictionary(DictionaryMethod method,
                                                  learning::AffinityProvider& psi,
                                                  const learning::CategoryMembers& elements,
                                                  const TrainerOptions& options, bool vision,
                                                  ThreadPool* pool) {
  switch (method) {
    case DictionaryMethod::kGreedy: {
      // From scratch only the vision dictionary is bounded: LMVGs are few,
      // a greedy vision dictionary holds every part of every photo.
      RC_ASSIGN_OR_RETURN(auto all, learning::GreedyDictionary(elements, psi.size()));
      if (!vision) return all;
      return BoundGreedy(std::move(all), options.max_vision_exemplars,
                         options.vision_batching.seed);
    }
    case DictionaryMethod::kAffinityPropagation: {
      RC_ASSIGN_OR_RETURN(auto ap, learning::RunAffinityPropagation(psi, elements, options.ap, pool));
      if (!ap.all_converged) {
        Logger("core")->warn("affinity propagation did not converge in every category");
      }
      return ap.exemplars;
    }
    case DictionaryMethod::kMcabe:
      if (vision) {
        RC_ASSIGN_OR_RETURN(auto r, learning::RunMcabeOffline(psi, elements,
                                                              options.vision_batching, pool));
        return r.exemplars;
      } else {
        RC_ASSIGN_OR_RETURN(auto r, learning::RunMcabeCore(psi, elements, options.laser_mcabe, pool));
        return r.exemplars;
      }
  }
  return InternalError("unknown dictionary method");
}

const char* DictionaryMethodName(DictionaryMethod m) {
  switch (m) {
    case DictionaryMethod::kGreedy: return "greedy";
    case DictionaryMethod::kAffinityPropagation: return "ap";
    case DictionaryMethod::kMcabe: return "mcabe";
  }
  return "?";
}

Result<DictionaryMethod> ParseDictionaryMethod(std::string_view name) {
  if (name == "greedy") return DictionaryMethod::kGreedy;
  if (name == "ap") return DictionaryMethod::kAffinityPropagation;
  if (name == "mcabe") return DictionaryMethod::kMcabe;
  return InvalidArgumentError("unknown dictionary method '" + std::string(name) +
                              "' (greedy, ap, mcabe)");
}

TrainerOptions::TrainerOptions() {
  // Vision affinities are negative distances: the summation cost (paper §6.2).
  vision_batching.mcabe.cost_variant = learning::CostVariant::kSummation;
}

Status TrainerOptions::Validate() const {
  RC_RETURN_IF_ERROR(runtime.Validate());
  RC_RETURN_IF_ERROR(vocabulary.Validate());
  RC_RETURN_IF_ERROR(laser_mcabe.Validate());
  RC_RETURN_IF_ERROR(vision_batching.Validate());
  if (vocabulary_scan_stride < 1) return InvalidArgumentError("vocabulary_scan_stride must be >= 1");
  if (max_images_per_room < 0) return InvalidArgumentError("max_images_per_room must be >= 0");
  RC_RETURN_IF_ERROR(CheckPositive("max_laser_exemplars", max_laser_exemplars));
  RC_RETURN_IF_ERROR(CheckPositive("max_vision_exemplars", max_vision_exemplars));
  RC_RETURN_IF_ERROR(
      CheckRange("laser_balance_std_penalty", laser_balance_std_penalty, 0, kMaxStdPenalty));
  return CheckRange("laser_weight", laser_weight, 0, 1);
}

namespace {

// The parts of one modality being learned: elements 0..n-1 of an affinity
// provider, with the category of each.
struct LabelledGraphs {
  std::vector<lmvg::Graph> graphs;
  std::vector<CategoryId> labels;
  std::vector<int> room;  // per graph: its index in the training rooms
};

struct LabelledParts {
  std::vector<vision::FeatureMatrix> image_features;  // per used image
  std::vector<CategoryId> image_labels;               // per used image
  std::vector<std::vector<float>> vectors;            // per part, all images
  std::vector<CategoryId> labels;                     // per part
  std::vector<int64_t> image;                         // per part: its image
  std::vector<int> image_room;                        // per used image: its training room
};

// Shared plumbing of TrainModel and UpdateModel: progress, cancellation.
struct Run {
  const TrainingProgress& progress;
  const TrainingCancelled& cancelled;
  void Tell(std::string_view stage, double f) const {
    if (progress) progress(stage, f);
  }
  bool Stop() const { return cancelled && cancelled(); }
};

Status Cancelled() { return CancelledError("training cancelled"); }

// Ids of category c's elements among `labels`, for every category (a
// category may be empty).
learning::CategoryMembers MembersOf(const std::vector<CategoryId>& labels,
                                    const CategorySet& categories, int first_id = 0) {
  learning::CategoryMembers m;
  m.members.resize(categories.size());
  for (int c = 0; c < categories.size(); ++c) m.names.push_back(categories.name(c));
  for (std::size_t i = 0; i < labels.size(); ++i) {
    m.members[labels[i]].push_back(first_id + static_cast<learning::ElementId>(i));
  }
  return m;
}

bool EveryCategoryHas(const learning::CategoryMembers& m) {
  return std::all_of(m.members.begin(), m.members.end(),
                     [](const auto& ids) { return !ids.empty(); });
}

// step(i) for i in [0, n) on the pool. A failed step's status comes back
// first (lowest i, with its context), then cancellation; each finished step
// moves `stage`'s progress from `from` towards `to`.
Status ParallelSteps(ThreadPool* pool, std::size_t n, const Run& run, std::string_view stage,
                     double from, double to, const std::function<Status(std::size_t)>& step) {
  std::vector<Status> status(n);
  std::mutex progress_mutex;
  std::size_t done = 0;
  ParallelFor(pool, n, [&](std::size_t i) {
    if (run.Stop()) return;
    status[i] = step(i);
    if (!status[i].ok()) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    run.Tell(stage, from + (to - from) * static_cast<double>(done) / static_cast<double>(n));
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  if (run.Stop()) return Cancelled();
  return Status::Ok();
}

// Step 2 of training: one LMVG per short tour, rooms in parallel, over
// `vocabulary`. Progress runs from `from` to `to`.
Result<LabelledGraphs> BuildLmvgs(const std::vector<TrainingRoom>& rooms,
                                  const laser::Vocabulary& vocabulary,
                                  const TrainerOptions& options, ThreadPool* pool, const Run& run,
                                  double from, double to) {
  LabelledGraphs out;
  if (vocabulary.empty()) return out;
  std::vector<std::vector<lmvg::Graph>> room_graphs(rooms.size());
  RC_RETURN_IF_ERROR(
      ParallelSteps(pool, rooms.size(), run, "lmvg", from, to, [&](std::size_t r) -> Status {
        auto tours =
            laser::BuildSessionLmvgs(*rooms[r].session, vocabulary, options.runtime.pipeline);
        if (!tours.ok()) return tours.status().WithContext("room " + rooms[r].session->session_id);
        for (auto& t : *tours) room_graphs[r].push_back(std::move(t.graph));
        return Status::Ok();
      }));
  for (std::size_t r = 0; r < rooms.size(); ++r) {
    for (auto& g : room_graphs[r]) {
      out.graphs.push_back(std::move(g));
      out.labels.push_back(rooms[r].category);
      out.room.push_back(static_cast<int>(r));
    }
  }
  return out;
}

// ψ between LMVGs (SPEC §7) as an affinity provider, polling cancellation.
// The provider's function owns the matcher and the hashed graphs.
Result<std::unique_ptr<learning::FunctionAffinityProvider>> LaserAffinities(
    const std::vector<const lmvg::Graph*>& graphs, const TrainerOptions& options,
    ThreadPool* pool, const Run& run) {
  RC_ASSIGN_OR_RETURN(auto fast, matching::MakeFastMatcher(options.runtime.matching));
  auto batch = std::make_shared<matching::BatchMatcher>(
      std::shared_ptr<const matching::GraphMatcher>(std::move(fast)), options.runtime.batch,
      nullptr);
  auto hashed = std::make_shared<std::vector<matching::HashedGraph>>();
  for (const lmvg::Graph* g : graphs) hashed->push_back(matching::Hashed(*g));
  const Run* r = &run;
  return learning::FunctionAffinityProvider::Create(
      static_cast<int>(graphs.size()),
      [batch, hashed, r](learning::ElementId a, learning::ElementId b) -> Result<double> {
        if (r->Stop()) return Cancelled();
        return batch->Psi((*hashed)[a], (*hashed)[b]);
      },
      {}, pool);
}

// Step 4: per image, the features of its filtered regions (at most
// max_images_per_room images of each room). Progress from `from` to `to`.
Result<LabelledParts> ExtractVisionParts(const std::vector<TrainingRoom>& rooms,
                                         const TrainerOptions& options, ThreadPool* pool,
                                         const Run& run, std::string* extractor_name, double from,
                                         double to) {
  RC_ASSIGN_OR_RETURN(auto extractor, vision::CreateFeatureExtractor(options.runtime.features));
  *extractor_name = extractor->name();
  RC_ASSIGN_OR_RETURN(auto parts_extractor, vision::VisionPartExtractor::Create(
                                                options.runtime.vision, std::move(extractor)));
  std::vector<const sensor::Image*> images;
  LabelledParts out;
  for (std::size_t room = 0; room < rooms.size(); ++room) {
    const TrainingRoom& r = rooms[room];
    const int n = std::min<int>(static_cast<int>(r.session->images.size()),
                                options.max_images_per_room);
    for (int i = 0; i < n; ++i) {
      images.push_back(&r.session->images[i]);
      out.image_labels.push_back(r.category);
      out.image_room.push_back(static_cast<int>(room));
    }
  }
  out.image_features.resize(images.size());
  RC_RETURN_IF_ERROR(ParallelSteps(
      pool, images.size(), run, "vision parts", from, to, [&](std::size_t i) -> Status {
        auto parts = parts_extractor.Extract(vision::ViewOf(*images[i]));
        if (!parts.ok()) return parts.status().WithContext("training image " + std::to_string(i));
        out.image_features[i] = std::move(parts->features);
        return Status::Ok();
      }));
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto& f = out.image_features[i];
    for (int r = 0; r < f.rows(); ++r) {
      out.vectors.emplace_back(f.row(r).data(), f.row(r).data() + f.cols());
      out.labels.push_back(out.image_labels[i]);
      out.image.push_back(static_cast<int64_t>(i));
    }
  }
  return out;
}

// The vision dictionary from chosen exemplar ids into `vectors`; `sources`
// gives each vector's image (-1: none known), kept for calibration.
vision::VisionDictionary VisionDictionaryOf(const learning::CategoryMembers& exemplars,
                                            const std::vector<std::vector<float>>& vectors,
                                            const std::vector<int64_t>& sources,
                                            const CategorySet& categories) {
  vision::VisionDictionary d;
  const int dim = static_cast<int>(vectors[0].size());
  d.categories = categories;
  d.exemplars.resize(categories.size());
  d.sources.resize(categories.size());
  for (int c = 0; c < categories.size(); ++c) {
    auto& rows = d.exemplars[c];
    rows.resize(static_cast<int>(exemplars.members[c].size()), dim);
    for (std::size_t j = 0; j < exemplars.members[c].size(); ++j) {
      const auto id = exemplars.members[c][j];
      for (int k = 0; k < dim; ++k) rows(static_cast<int>(j), k) = vectors[id][k];
      d.sources[c].push_back(sources[id]);
    }
  }
  return d;
}

// τ: each training part scored against the dictionary without the exemplars
// of its own image, so its own copy cannot make τ look perfect.
Result<double> CalibrateOnParts(const LabelledParts& parts, const vision::VisionDictionary& dict) {
  Eigen::MatrixXf best(static_cast<int>(parts.vectors.size()), dict.categories.size());
  int first = 0;
  for (std::size_t i = 0; i < parts.image_features.size(); ++i) {
    const int n = static_cast<int>(parts.image_features[i].rows());
    if (n == 0) continue;
    RC_ASSIGN_OR_RETURN(Eigen::MatrixXf rows,
                        vision::BestCategoryAffinities(parts.image_features[i], dict,
                                                       static_cast<int64_t>(i)));
    best.block(first, 0, rows.rows(), rows.cols()) = rows;
    first += n;
  }
  RC_ASSIGN_OR_RETURN(auto calibration, vision::CalibrateTemperature(best, parts.labels));
  return calibration.temperature;
}

std::vector<std::string> SessionIds(const std::vector<TrainingRoom>& rooms,
                                    std::vector<std::string> ids = {}) {
  for (const TrainingRoom& r : rooms) {
    if (!r.session->session_id.empty()) ids.push_back(r.session->session_id);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

Status CheckRooms(const std::vector<TrainingRoom>& rooms, const CategorySet& categories) {
  for (const TrainingRoom& r : rooms) {
    if (r.session == nullptr) return InvalidArgumentError("a training room has no session");
    if (r.category < 0 || r.category >= categories.size()) {
      return InvalidArgumentError("training room " + r.session->session_id + " has category " +
                                  std::to_string(r.category) + " outside the " +
                                  std::to_string(categories.size()) + " categories");
    }
  }
  return Status::Ok();
}

// Every category's exemplars in one list, with their category and room, to
// score training LMVGs against the exemplars of other rooms only.
class ExemplarsOutsideOwnRoom {
 public:
  ExemplarsOutsideOwnRoom(const std::vector<std::vector<learning::ElementId>>& exemplars,
                          const std::function<int(learning::ElementId)>& room_of)
      : by_category_(exemplars.size()) {
    for (std::size_t c = 0; c < exemplars.size(); ++c) {
      for (learning::ElementId id : exemplars[c]) {
        ids_.push_back(id);
        category_.push_back(static_cast<CategoryId>(c));
        room_.push_back(room_of(id));
      }
    }
    row_.resize(ids_.size());
  }

  // ψ of `lmvg` to each category's exemplars, leaving out those of room
  // `own` (exemplars of no room, -1, are always kept). Valid until the next
  // call.
  Result<const std::vector<std::vector<double>>*> Psi(learning::AffinityProvider& psi,
                                                      learning::ElementId lmvg, int own) {
    RC_RETURN_IF_ERROR(psi.Affinities(lmvg, ids_, row_));
    for (auto& v : by_category_) v.clear();
    for (std::size_t e = 0; e < ids_.size(); ++e) {
      if (room_[e] < 0 || room_[e] != own) by_category_[category_[e]].push_back(row_[e]);
    }
    return &by_category_;
  }

 private:
  std::vector<learning::ElementId> ids_;
  std::vector<CategoryId> category_;
  std::vector<int> room_;
  std::vector<double> row_;
  std::vector<std::vector<double>> by_category_;
};

}  // namespace

Result<std::vector<double>> CalibrateLaserTemperature(
    learning::AffinityProvider& psi, const std::vector<learning::ElementId>& scored,
    const std::vector<CategoryId>& labels,
    const std::vector<std::vector<learning::ElementId>>& exemplars,
    const std::function<int(learning::ElementId)>& room_of, const std::vector<LaserVote>& votes,
    const std::vector<double>& scale) {
  const int k = static_cast<int>(exemplars.size());
  if (scored.size() != labels.size()) {
    return InvalidArgumentError(std::to_string(scored.size()) + " scored LMVGs but " +
                                std::to_string(labels.size()) + " labels");
  }
  if (!scale.empty() && static_cast<int>(scale.size()) != k) {
    return InvalidArgumentError(std::to_string(scale.size()) + " category scales for " +
                                std::to_string(k) + " categories");
  }
  ExemplarsOutsideOwnRoom others(exemplars, room_of);
  const int n = static_cast<int>(scored.size());
  std::vector<Eigen::MatrixXf> mu(votes.size(), Eigen::MatrixXf(n, k));
  for (int i = 0; i < n; ++i) {
    RC_ASSIGN_OR_RETURN(const auto* by, others.Psi(psi, scored[i], room_of(scored[i])));
    const auto& by_category = *by;
    for (std::size_t v = 0; v < votes.size(); ++v) {
      for (int c = 0; c < k; ++c) {
        mu[v](i, c) = by_category[c].empty()
                          ? -INFINITY
                          : static_cast<float>(LaserCategoryScore(by_category[c], votes[v]) /
                                               (scale.empty() ? 1.0 : scale[c]));
      }
    }
  }
  std::vector<double> out;
  for (std::size_t v = 0; v < votes.size(); ++v) {
    RC_ASSIGN_OR_RETURN(auto t, vision::CalibrateTemperature(mu[v], labels));
    out.push_back(t.temperature);
  }
  return out;
}

namespace {

// The laser answers of the training rooms of `scored`, each LMVG voting as
// ModelRuntime::LaserVote would but with the exemplars of other rooms only:
// per room (in first-seen order) its room id, label, whether its category has
// an exemplar outside it, and each rule's soft vote over its LMVGs.
struct LaserRoomAnswers {
  std::vector<int> room;
  std::vector<CategoryId> label;
  std::vector<bool> recallable;
  std::vector<std::vector<Distribution>> answer;  // [room][rule]
};

Result<LaserRoomAnswers> LaserAnswersOutsideOwnRoom(
    learning::AffinityProvider& psi, const std::vector<learning::ElementId>& scored,
    const std::vector<CategoryId>& labels,
    const std::vector<std::vector<learning::ElementId>>& exemplars,
    const std::function<int(learning::ElementId)>& room_of, const std::vector<LaserRule>& rules) {
  const int k = static_cast<int>(exemplars.size());
  if (scored.size() != labels.size()) {
    return InvalidArgumentError(std::to_string(scored.size()) + " scored LMVGs but " +
                                std::to_string(labels.size()) + " labels");
  }
  ExemplarsOutsideOwnRoom others(exemplars, room_of);
  std::map<int, int> slot_of_room;
  LaserRoomAnswers out;
  std::vector<std::vector<std::vector<Distribution>>> votes;  // [room][rule][lmvg]
  for (std::size_t i = 0; i < scored.size(); ++i) {
    if (labels[i] < 0 || labels[i] >= k) {
      return InvalidArgumentError("scored LMVG " + std::to_string(i) + " has category " +
                                  std::to_string(labels[i]) + " outside [0, " +
                                  std::to_string(k) + ")");
    }
    const int own = room_of(scored[i]);
    if (own < 0) {
      return InvalidArgumentError("scored LMVG " + std::to_string(i) +
                                  " has no room: a room's LMVGs vote together");
    }
    RC_ASSIGN_OR_RETURN(const auto* by, others.Psi(psi, scored[i], own));
    const auto& by_category = *by;
    auto [it, fresh] = slot_of_room.try_emplace(own, static_cast<int>(out.label.size()));
    if (fresh) {
      out.room.push_back(own);
      out.label.push_back(labels[i]);
      out.recallable.push_back(!by_category[labels[i]].empty());
      votes.emplace_back(rules.size());
    } else if (out.label[it->second] != labels[i]) {
      return InvalidArgumentError("room " + std::to_string(own) + " has LMVGs of categories " +
                                  std::to_string(out.label[it->second]) + " and " +
                                  std::to_string(labels[i]));
    }
    for (std::size_t r = 0; r < rules.size(); ++r) {
      RC_ASSIGN_OR_RETURN(Distribution d,
                          LaserVoteDistribution(by_category, rules[r].vote, rules[r].temperature));
      votes[it->second][r].push_back(std::move(d));
    }
  }
  out.answer.resize(votes.size());
  for (std::size_t m = 0; m < votes.size(); ++m) {
    for (std::size_t r = 0; r < rules.size(); ++r) {
      RC_ASSIGN_OR_RETURN(Distribution d, SoftVote(votes[m][r], k));
      out.answer[m].push_back(std::move(d));
    }
  }
  return out;
}

}  // namespace

Result<std::vector<std::vector<double>>> FitLaserRecallBalances(
    learning::AffinityProvider& psi, const std::vector<learning::ElementId>& scored,
    const std::vector<CategoryId>& labels,
    const std::vector<std::vector<learning::ElementId>>& exemplars,
    const std::function<int(learning::ElementId)>& room_of, const std::vector<LaserRule>& rules,
    double std_penalty) {
  const int k = static_cast<int>(exemplars.size());
  RC_ASSIGN_OR_RETURN(LaserRoomAnswers answers,
                      LaserAnswersOutsideOwnRoom(psi, scored, labels, exemplars, room_of, rules));
  std::vector<std::vector<double>> out;
  for (std::size_t r = 0; r < rules.size(); ++r) {
    std::vector<Distribution> rooms;
    std::vector<CategoryId> truth;
    for (std::size_t m = 0; m < answers.label.size(); ++m) {
      if (!answers.recallable[m]) continue;
      rooms.push_back(answers.answer[m][r]);
      truth.push_back(answers.label[m]);
    }
    RC_ASSIGN_OR_RETURN(std::vector<double> w, FitRecallBalance(rooms, truth, k, std_penalty));
    out.push_back(std::move(w));
  }
  return out;
}

namespace {

// The balances of the four runtime rules (mean / best vote, τ off / on; a
// rule whose τ is not calibrated is left out).
Result<std::vector<LaserBalance>> FitModelLaserBalances(
    learning::AffinityProvider& psi, const std::vector<learning::ElementId>& scored,
    const std::vector<CategoryId>& labels,
    const std::vector<std::vector<learning::ElementId>>& exemplars,
    const std::function<int(learning::ElementId)>& room_of, double temperature_mean,
    double temperature_best, double std_penalty) {
  std::vector<LaserRule> rules = {{LaserVote::kMean, 0}, {LaserVote::kBest, 0}};
  if (temperature_mean > 0) rules.push_back({LaserVote::kMean, temperature_mean});
  if (temperature_best > 0) rules.push_back({LaserVote::kBest, temperature_best});
  RC_ASSIGN_OR_RETURN(auto weights,
                      FitLaserRecallBalances(psi, scored, labels, exemplars, room_of, rules,
                                             std_penalty));
  std::vector<LaserBalance> out;
  for (std::size_t r = 0; r < rules.size(); ++r) {
    out.push_back({rules[r].vote, rules[r].temperature > 0, std::move(weights[r])});
  }
  return out;
}

// An update's balance: per rule, the mean of the current and the new rooms'
// log-weights, weighted by how many rooms each was fitted on (the old LMVGs
// are not kept, so the balance cannot be refitted on all rooms; a batch of a
// few rooms alone would overfit k free weights). A rule the current
// dictionary has no balance for takes the new fit.
std::vector<LaserBalance> BlendLaserBalances(const std::vector<LaserBalance>& current,
                                             std::size_t current_rooms,
                                             std::vector<LaserBalance> fresh,
                                             std::size_t fresh_rooms) {
  const double total = static_cast<double>(current_rooms + fresh_rooms);
  for (LaserBalance& b : fresh) {
    for (const LaserBalance& c : current) {
      if (c.vote != b.vote || c.temperature != b.temperature || c.weight.size() != b.weight.size())
        continue;
      for (std::size_t i = 0; i < b.weight.size(); ++i) {
        b.weight[i] = std::exp((static_cast<double>(current_rooms) * std::log(c.weight[i]) +
                                static_cast<double>(fresh_rooms) * std::log(b.weight[i])) /
                               total);
      }
    }
  }
  return fresh;
}

}  // namespace

namespace {

// The four laser vote rules of the runtime (mean / best vote, τ off / on; a
// rule whose τ is not calibrated is left out).
std::vector<LaserRule> RuntimeLaserRules(const RoomModel& model) {
  std::vector<LaserRule> rules = {{LaserVote::kMean, 0}, {LaserVote::kBest, 0}};
  if (model.laser_temperature_mean > 0) rules.push_back({LaserVote::kMean, model.laser_temperature_mean});
  if (model.laser_temperature_best > 0) rules.push_back({LaserVote::kBest, model.laser_temperature_best});
  return rules;
}

// Each training room's vision answer as the runtime would give it, but
// against the exemplars of other rooms only (unavailable without images).
Result<std::vector<Distribution>> VisionAnswersOutsideOwnRoom(const LabelledParts& parts,
                                                              const vision::VisionDictionary& dict,
                                                              int num_rooms, ThreadPool* pool,
                                                              const Run& run, double from,
                                                              double to) {
  const int k = dict.categories.size();
  vision::VisionDictionary by_room = dict;  // sources: the exemplar's room
  for (auto& sources : by_room.sources) {
    for (int64_t& s : sources) s = s >= 0 ? parts.image_room[static_cast<std::size_t>(s)] : -1;
  }
  std::vector<Distribution> image_answer(parts.image_features.size(), Distribution::Unavailable(k));
  RC_RETURN_IF_ERROR(ParallelSteps(
      pool, parts.image_features.size(), run, "fusion", from, to, [&](std::size_t i) -> Status {
        if (parts.image_features[i].rows() == 0) return Status::Ok();
        RC_ASSIGN_OR_RETURN(std::vector<double> p,
                            vision::CategorizeImage(parts.image_features[i], by_room,
                                                    parts.image_room[i]));
        image_answer[i] = Distribution{std::move(p), true};
        return Status::Ok();
      }));
  std::vector<std::vector<Distribution>> per_room(num_rooms);
  for (std::size_t i = 0; i < image_answer.size(); ++i) {
    per_room[parts.image_room[i]].push_back(image_answer[i]);
  }
  std::vector<Distribution> out;
  for (const auto& images : per_room) {
    RC_ASSIGN_OR_RETURN(Distribution d, SoftVote(images, k));
    out.push_back(std::move(d));
  }
  return out;
}

// Step 6 of TrainModel: the fusion of every laser rule, with and without the
// laser balance (docs/spec.md §10.1).
Result<std::vector<FusionCalibration>> CalibrateFusion(const RoomModel& model,
                                                       const LaserRoomAnswers& laser,
                                                       const std::vector<LaserRule>& rules,
                                                       const std::vector<Distribution>& vision,
                                                       const std::vector<CategoryId>& room_label,
                                                       const TrainerOptions& options) {
  const int k = model.categories.size();
  std::vector<FusionCalibration> out;
  for (std::size_t r = 0; r < rules.size(); ++r) {
    const bool temperature = rules[r].temperature > 0;
    const std::vector<double>* balance = model.laser_balance_for(rules[r].vote, temperature);
    for (bool balanced : {false, true}) {
      if (balanced && balance == nullptr) continue;
      std::vector<Distribution> l, v;
      std::vector<CategoryId> y;
      for (std::size_t m = 0; m < laser.room.size(); ++m) {
        if (!laser.recallable[m]) continue;
        Distribution d = laser.answer[m][r];
        if (balanced) {
          RC_ASSIGN_OR_RETURN(d, ApplyRecallBalance(d, *balance));
        }
        l.push_back(std::move(d));
        v.push_back(vision[laser.room[m]]);
        y.push_back(room_label[laser.room[m]]);
      }
      RC_ASSIGN_OR_RETURN(
          FusionCalibration f,
          FitFusionCalibration(l, v, y, k,
                               options.learn_laser_weight ? std::nullopt
                                                          : std::optional<double>(options.laser_weight),
                               options.laser_weight));
      f.vote = rules[r].vote;
      f.temperature = temperature;
      f.laser_balance = balanced;
      out.push_back(std::move(f));
    }
  }
  return out;
}

}  // namespace

Result<RoomModel> TrainModel(const std::vector<TrainingRoom>& rooms,
                             const CategorySet& categories, const TrainerOptions& options,
                             ThreadPool* pool, const TrainingProgress& progress,
                             TrainingReport* report, const TrainingCancelled& cancelled) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (rooms.empty()) return InvalidArgumentError("no training rooms");
  RC_RETURN_IF_ERROR(CheckRooms(rooms, categories));
  auto log = Logger("core");
  const Run run{progress, cancelled};
  TrainingReport local;
  TrainingReport& rep = report ? *report : local;
  rep = TrainingReport{};
  rep.rooms = static_cast<int>(rooms.size());
  rep.lmvgs_per_category.assign(categories.size(), 0);

  RoomModel model;
  model.categories = categories;
  model.laser_weight = options.laser_weight;
  model.training_sessions = SessionIds(rooms);
  LaserRoomAnswers laser_answers;  // for the fusion step
  std::vector<LaserRule> laser_rules;

  // 1. Vocabulary (layers 2, 3) from a stride of the training scans.
  run.Tell("vocabulary", 0.0);
  std::vector<laser::ScanView> views;
  for (const TrainingRoom& r : rooms) {
    for (std::size_t i = 0; i < r.session->scans.size();
         i += static_cast<std::size_t>(options.vocabulary_scan_stride)) {
      views.push_back(laser::ViewOf(r.session->scans[i]));
    }
  }
  if (!views.empty()) {
    RC_ASSIGN_OR_RETURN(model.vocabulary,
                        laser::Vocabulary::LearnFromScans(views, options.vocabulary));
  }
  if (run.Stop()) return Cancelled();

  // 2. LMVGs, one per short tour.
  RC_ASSIGN_OR_RETURN(LabelledGraphs laser,
                      BuildLmvgs(rooms, model.vocabulary, options, pool, run, 0.05, 0.4));
  for (CategoryId c : laser.labels) ++rep.lmvgs_per_category[c];
  rep.lmvgs = static_cast<int>(laser.graphs.size());

  // 3. Laser dictionary. Every category needs LMVGs; otherwise laser is off.
  const learning::CategoryMembers graph_members = MembersOf(laser.labels, categories);
  if (!laser.graphs.empty() && !EveryCategoryHas(graph_members)) {
    log->warn("some categories have no LMVG: the model has no laser modality");
  }
  if (EveryCategoryHas(graph_members)) {
    run.Tell("laser dictionary", 0.4);
    std::vector<const lmvg::Graph*> ptrs;
    for (const auto& g : laser.graphs) ptrs.push_back(&g);
    RC_ASSIGN_OR_RETURN(auto psi, LaserAffinities(ptrs, options, pool, run));
    RC_ASSIGN_OR_RETURN(auto exemplars, SelectDictionary(options.laser_method, *psi, graph_members,
                                                         options, false, pool));
    for (int c = 0; c < exemplars.num_categories(); ++c) {
      for (learning::ElementId id : exemplars.members[c]) {
        model.laser_exemplars.push_back(laser.graphs[id]);
        model.laser_categories.push_back(c);
      }
    }
    rep.laser_exemplars = static_cast<int>(model.laser_exemplars.size());
    run.Tell("laser temperature", 0.55);
    std::vector<learning::ElementId> all(laser.graphs.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<learning::ElementId>(i);
    const auto room_of = [&](learning::ElementId id) { return laser.room[id]; };
    RC_ASSIGN_OR_RETURN(std::vector<double> t,
                        CalibrateLaserTemperature(*psi, all, laser.labels, exemplars.members,
                                                  room_of, {LaserVote::kMean, LaserVote::kBest}));
    model.laser_temperature_mean = t[0];
    model.laser_temperature_best = t[1];
    run.Tell("laser recall balance", 0.57);
    RC_ASSIGN_OR_RETURN(
        model.laser_balance,
        FitModelLaserBalances(*psi, all, laser.labels, exemplars.members, room_of,
                              model.laser_temperature_mean, model.laser_temperature_best,
                              options.laser_balance_std_penalty));
    laser_rules = RuntimeLaserRules(model);
    RC_ASSIGN_OR_RETURN(laser_answers,
                        LaserAnswersOutsideOwnRoom(*psi, all, laser.labels, exemplars.members,
                                                   room_of, laser_rules));
  }
  if (run.Stop()) return Cancelled();

  // 4. Vision parts.
  run.Tell("vision parts", 0.6);
  RC_ASSIGN_OR_RETURN(LabelledParts parts, ExtractVisionParts(rooms, options, pool, run,
                                                              &model.feature_extractor, 0.6, 0.85));
  rep.images = static_cast<int>(parts.image_features.size());
  rep.vision_parts = static_cast<int>(parts.vectors.size());
  const learning::CategoryMembers part_members = MembersOf(parts.labels, categories);
  if (!parts.vectors.empty() && !EveryCategoryHas(part_members)) {
    log->warn("some categories have no image: the model has no vision modality");
  }

  // 5. Vision dictionary and temperature.
  if (EveryCategoryHas(part_members)) {
    run.Tell("vision dictionary", 0.85);
    RC_ASSIGN_OR_RETURN(auto psi, learning::VectorAffinityProvider::Create(parts.vectors));
    RC_ASSIGN_OR_RETURN(auto exemplars, SelectDictionary(options.vision_method, *psi, part_members,
                                                         options, true, pool));
    model.vision = VisionDictionaryOf(exemplars, parts.vectors, parts.image, categories);
    if (!options.runtime.features.dnn.model_path.empty()) {
      model.feature_config = options.runtime.features.dnn;
    }
    rep.vision_exemplars = exemplars.total();
    RC_ASSIGN_OR_RETURN(model.vision.temperature, CalibrateOnParts(parts, model.vision));
    rep.temperature = model.vision.temperature;
    // 6. Fusion, learned when both modalities are there.
    if (model.has_laser() && !laser_answers.room.empty()) {
      run.Tell("fusion", 0.95);
      RC_ASSIGN_OR_RETURN(std::vector<Distribution> vision_answers,
                          VisionAnswersOutsideOwnRoom(parts, model.vision,
                                                      static_cast<int>(rooms.size()), pool, run,
                                                      0.95, 0.99));
      std::vector<CategoryId> room_label;
      for (const TrainingRoom& r : rooms) room_label.push_back(r.category);
      RC_ASSIGN_OR_RETURN(model.fusion, CalibrateFusion(model, laser_answers, laser_rules,
                                                        vision_answers, room_label, options));
      // Servers that read only laser_weight fuse with the w of the default
      // rule (mean vote, τ off, laser balance on).
      if (const FusionCalibration* f = model.fusion_for(LaserVote::kMean, false, true)) {
        model.laser_weight = f->laser_weight;
      }
      rep.fusion = model.fusion;
    }
    model.vision.sources.clear();  // only needed for calibration
  }
  rep.laser_temperature_mean = model.laser_temperature_mean;
  rep.laser_temperature_best = model.laser_temperature_best;
  run.Tell("done", 1.0);
  if (!model.has_laser() && !model.has_vision()) {
    return FailedPreconditionError(
        "training produced no dictionary: every category needs at least one LMVG (tours of "
        "enough scans) or one image");
  }
  log->info("trained: {} rooms, {} LMVGs → {} laser exemplars (τ mean vote {:.4g}, best vote "
            "{:.4g}), {} parts of {} images → {} vision exemplars (τ = {:.4g})",
            rep.rooms, rep.lmvgs, rep.laser_exemplars, rep.laser_temperature_mean,
            rep.laser_temperature_best, rep.vision_parts, rep.images, rep.vision_exemplars,
            rep.temperature);
  return model;
}

namespace {

learning::OnlineMcabeOptions OnlineOptions(const learning::MiniBatchOptions& batching,
                                           int max_size) {
  learning::OnlineMcabeOptions o;
  o.batching = batching;
  o.max_dictionary_size = max_size;
  return o;
}

// The stacked exemplars of one modality after an incremental step: MCABE's
// online mode, or for greedy every element (greedy keeps all parts) up to
// the same bound as from scratch.
Result<learning::CategoryMembers> StackIncrementally(
    DictionaryMethod method, learning::AffinityProvider& psi,
    const learning::CategoryMembers& current, const learning::CategoryMembers& batch,
    const learning::OnlineMcabeOptions& online, const CategorySet& categories, ThreadPool* pool,
    std::string_view modality, std::string_view limit_name, int* compression_epochs) {
  if (batch.total() == 0) return current;
  if (method == DictionaryMethod::kGreedy) {
    learning::CategoryMembers all = current;
    for (int c = 0; c < all.num_categories(); ++c) {
      all.members[c].insert(all.members[c].end(), batch.members[c].begin(),
                            batch.members[c].end());
    }
    return BoundGreedy(std::move(all), online.max_dictionary_size, online.batching.seed);
  }
  std::vector<std::string> names;
  for (int c = 0; c < categories.size(); ++c) names.push_back(categories.name(c));
  RC_ASSIGN_OR_RETURN(auto learner, learning::OnlineMcabe::Create(psi, categories.size(), online,
                                                                  names, pool));
  RC_RETURN_IF_ERROR(learner.Seed(current));
  if (Status s = learner.AddBatch(batch); !s.ok()) {
    return s.WithContext(std::string(modality) + " dictionary (raise " + std::string(limit_name) +
                         " or retrain from scratch)");
  }
  *compression_epochs = learner.history().back().compression_epochs;
  return learner.dictionary();
}

}  // namespace

Result<RoomModel> UpdateModel(const RoomModel& current, const std::vector<TrainingRoom>& new_rooms,
                              const TrainerOptions& options, ThreadPool* pool,
                              const TrainingProgress& progress, TrainingReport* report,
                              const TrainingCancelled& cancelled) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (new_rooms.empty()) return InvalidArgumentError("no new training rooms");
  if (options.laser_method == DictionaryMethod::kAffinityPropagation ||
      options.vision_method == DictionaryMethod::kAffinityPropagation) {
    return FailedPreconditionError(
        "affinity propagation has no incremental mode: retrain from scratch");
  }
  if (!current.has_laser() && !current.has_vision()) {
    return FailedPreconditionError("the current dictionary is empty: train from scratch");
  }
  const CategorySet& categories = current.categories;
  RC_RETURN_IF_ERROR(CheckRooms(new_rooms, categories));
  auto log = Logger("core");
  const Run run{progress, cancelled};
  TrainingReport local;
  TrainingReport& rep = report ? *report : local;
  rep = TrainingReport{};
  rep.incremental = true;
  rep.rooms = static_cast<int>(new_rooms.size());
  rep.lmvgs_per_category.assign(categories.size(), 0);

  RoomModel model;
  model.categories = categories;
  model.vocabulary = current.vocabulary;  // the exemplar LMVGs are built on it
  model.laser_weight = current.laser_weight;
  model.fusion = current.fusion;  // kept, as w is: docs/spec.md §10.1
  model.feature_extractor = current.feature_extractor;
  model.feature_config = current.feature_config;  // the exemplars' CNN options stay theirs
  model.training_sessions = SessionIds(new_rooms, current.training_sessions);

  // Laser: the new rooms' LMVGs over the current vocabulary, stacked onto the
  // current exemplars (elements 0..P-1 of ψ are the current exemplars).
  run.Tell("lmvg", 0.0);
  RC_ASSIGN_OR_RETURN(LabelledGraphs laser,
                      BuildLmvgs(new_rooms, current.vocabulary, options, pool, run, 0.0, 0.35));
  for (CategoryId c : laser.labels) ++rep.lmvgs_per_category[c];
  rep.lmvgs = static_cast<int>(laser.graphs.size());
  if (current.vocabulary.empty()) {
    log->warn("the current dictionary has no laser vocabulary: the laser modality stays off "
              "(retrain from scratch to learn one)");
  }
  {
    const int p = static_cast<int>(current.laser_exemplars.size());
    // New LMVGs of some categories only would pull τ toward whatever favours
    // those categories: the current τ stays unless every category has some.
    std::pair<double, double> laser_temperature{current.laser_temperature_mean,
                                                current.laser_temperature_best};
    std::vector<LaserBalance> laser_balance = current.laser_balance;  // the same rule as τ
    const learning::CategoryMembers seed = MembersOf(current.laser_categories, categories);
    const learning::CategoryMembers batch = MembersOf(laser.labels, categories, p);
    std::vector<const lmvg::Graph*> ptrs;
    for (const auto& g : current.laser_exemplars) ptrs.push_back(&g);
    for (const auto& g : laser.graphs) ptrs.push_back(&g);
    learning::CategoryMembers stacked = seed;
    if (batch.total() > 0) {
      run.Tell("laser dictionary", 0.35);
      RC_ASSIGN_OR_RETURN(auto psi, LaserAffinities(ptrs, options, pool, run));
      learning::MiniBatchOptions batching;
      batching.mcabe = options.laser_mcabe;
      batching.seed = options.laser_mcabe.seed;
      RC_ASSIGN_OR_RETURN(stacked,
                          StackIncrementally(options.laser_method, *psi, seed, batch,
                                             OnlineOptions(batching, options.max_laser_exemplars),
                                             categories, pool, "laser", "max_laser_exemplars",
                                             &rep.laser_compression_epochs));
      if (EveryCategoryHas(batch) && EveryCategoryHas(stacked)) {
        // τ on the new LMVGs (the old ones are not kept), own room excluded;
        // the current exemplars come from other rooms.
        std::vector<learning::ElementId> scored;
        for (std::size_t i = 0; i < laser.graphs.size(); ++i)
          scored.push_back(static_cast<learning::ElementId>(p + i));
        const auto room_of = [&](learning::ElementId id) {
          return id < p ? -1 : laser.room[id - p];
        };
        RC_ASSIGN_OR_RETURN(std::vector<double> t,
                            CalibrateLaserTemperature(*psi, scored, laser.labels, stacked.members,
                                                      room_of,
                                                      {LaserVote::kMean, LaserVote::kBest}));
        laser_temperature = {t[0], t[1]};
        RC_ASSIGN_OR_RETURN(std::vector<LaserBalance> fresh,
                            FitModelLaserBalances(*psi, scored, laser.labels, stacked.members,
                                                  room_of, t[0], t[1],
                                                  options.laser_balance_std_penalty));
        laser_balance = BlendLaserBalances(current.laser_balance,
                                           current.training_sessions.size(), std::move(fresh),
                                           new_rooms.size());
      } else {
        log->warn("the new rooms do not cover every category: the laser τ and recall balance "
                  "are kept from the current dictionary, fitted to its exemplars before this "
                  "update");
      }
    }
    if (run.Stop()) return Cancelled();
    if (EveryCategoryHas(stacked)) {
      for (int c = 0; c < stacked.num_categories(); ++c) {
        for (learning::ElementId id : stacked.members[c]) {
          model.laser_exemplars.push_back(*ptrs[id]);
          model.laser_categories.push_back(c);
        }
      }
      model.laser_temperature_mean = laser_temperature.first;
      model.laser_temperature_best = laser_temperature.second;
      model.laser_balance = std::move(laser_balance);
    } else if (stacked.total() > 0) {
      log->warn("some categories still have no LMVG: the model has no laser modality");
    }
    rep.laser_exemplars = static_cast<int>(model.laser_exemplars.size());
  }

  // Vision: the new images' parts stacked onto the current exemplars,
  // described as the current ones were (its recorded CNN options with this
  // machine's model files: docs/spec.md §10.2), so the two stay comparable.
  run.Tell("vision parts", 0.6);
  TrainerOptions extraction = options;
  if (current.feature_config && !options.runtime.features.dnn.model_path.empty()) {
    extraction.runtime.features.dnn =
        RecordedWithLocalFiles(*current.feature_config, options.runtime.features.dnn);
  }
  std::string extractor;
  RC_ASSIGN_OR_RETURN(LabelledParts parts, ExtractVisionParts(new_rooms, extraction, pool, run,
                                                              &extractor, 0.6, 0.85));
  rep.images = static_cast<int>(parts.image_features.size());
  rep.vision_parts = static_cast<int>(parts.vectors.size());
  if (!parts.vectors.empty()) {
    if (current.has_vision() && extractor != current.feature_extractor) {
      return FailedPreconditionError("the current dictionary's vision exemplars come from the " +
                                     current.feature_extractor + " features and this trainer " +
                                     "extracts " + extractor + ": retrain from scratch");
    }
    model.feature_extractor = extractor;
  }
  {
    std::vector<std::vector<float>> vectors;
    std::vector<int64_t> sources;
    std::vector<CategoryId> labels;
    if (current.has_vision()) {
      for (int c = 0; c < categories.size(); ++c) {
        const auto& rows = current.vision.exemplars[c];
        for (int r = 0; r < rows.rows(); ++r) {
          vectors.emplace_back(rows.row(r).data(), rows.row(r).data() + rows.cols());
          sources.push_back(-1);  // no image of the new rooms
          labels.push_back(c);
        }
      }
    }
    const learning::CategoryMembers seed = MembersOf(labels, categories);
    const int p = static_cast<int>(vectors.size());
    for (std::size_t i = 0; i < parts.vectors.size(); ++i) {
      vectors.push_back(parts.vectors[i]);
      sources.push_back(parts.image[i]);
    }
    const learning::CategoryMembers batch = MembersOf(parts.labels, categories, p);
    learning::CategoryMembers stacked = seed;
    if (batch.total() > 0) {
      run.Tell("vision dictionary", 0.85);
      RC_ASSIGN_OR_RETURN(auto psi, learning::VectorAffinityProvider::Create(vectors));
      RC_ASSIGN_OR_RETURN(
          stacked,
          StackIncrementally(options.vision_method, *psi, seed, batch,
                             OnlineOptions(options.vision_batching, options.max_vision_exemplars),
                             categories, pool, "vision", "max_vision_exemplars",
                             &rep.vision_compression_epochs));
    }
    if (run.Stop()) return Cancelled();
    if (EveryCategoryHas(stacked)) {
      model.vision = VisionDictionaryOf(stacked, vectors, sources, categories);
      rep.vision_exemplars = stacked.total();
      if (EveryCategoryHas(batch) || !current.has_vision()) {
        // τ on the new parts (the old ones are not kept), own image excluded.
        RC_ASSIGN_OR_RETURN(model.vision.temperature, CalibrateOnParts(parts, model.vision));
      } else {
        // New parts of some categories only would pull τ toward whatever
        // favours those categories: keep the current τ.
        model.vision.temperature = current.vision.temperature;
      }
      model.vision.sources.clear();
      rep.temperature = model.vision.temperature;
    } else if (stacked.total() > 0) {
      log->warn("some categories still have no image: the model has no vision modality");
    }
  }
  rep.laser_temperature_mean = model.laser_temperature_mean;
  rep.laser_temperature_best = model.laser_temperature_best;
  run.Tell("done", 1.0);
  if (!model.has_laser() && !model.has_vision()) {
    return FailedPreconditionError("incremental training produced no dictionary");
  }
  log->info("updated: {} new rooms, {} LMVGs → {} laser exemplars ({} compression epochs), {} "
            "parts of {} images → {} vision exemplars ({} compression epochs, τ = {:.4g})",
            rep.rooms, rep.lmvgs, rep.laser_exemplars, rep.laser_compression_epochs,
            rep.vision_parts, rep.images, rep.vision_exemplars, rep.vision_compression_epochs,
            rep.temperature);
  return model;
}

}  // namespace roomcat::categorize
