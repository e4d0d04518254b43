#include "core/categorize/trainer.h"

#include <algorithm>
#include <mutex>

#include "core/common/logging.h"
#include "core/common/options.h"
#include "core/laser/scan_view.h"
#include "core/learning/affinity_provider.h"
#include "core/learning/category_members.h"
#include "core/learning/greedy.h"
#include "core/vision/sensor_image_adapter.h"

namespace roomcat::categorize {

Result<learning::CategoryMembers> SelectDictionary(DictionaryMethod method,
                                                  learning::AffinityProvider& psi,
                                                  const learning::CategoryMembers& elements,
                                                  const TrainerOptions& options, bool vision,
                                                  ThreadPool* pool) {
  switch (method) {
    case DictionaryMethod::kGreedy:
      return learning::GreedyDictionary(elements, psi.size());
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

namespace {

// Categories present among `labels`, and the element ids of each.
Result<learning::CategoryMembers> Members(const std::vector<CategoryId>& labels,
                                          const CategorySet& categories) {
  return learning::GroupByCategory(labels, categories);
}

}  // namespace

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
  return CheckRange("laser_weight", laser_weight, 0, 1);
}

Result<RoomModel> TrainModel(const std::vector<TrainingRoom>& rooms,
                             const CategorySet& categories, const TrainerOptions& options,
                             ThreadPool* pool, const TrainingProgress& progress,
                             TrainingReport* report, const TrainingCancelled& cancelled) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (rooms.empty()) return InvalidArgumentError("no training rooms");
  auto log = Logger("core");
  auto tell = [&](std::string_view stage, double f) {
    if (progress) progress(stage, f);
  };
  auto stop = [&] { return cancelled && cancelled(); };
  const Status kCancelled = CancelledError("training cancelled");
  TrainingReport local;
  TrainingReport& rep = report ? *report : local;
  rep = TrainingReport{};
  rep.rooms = static_cast<int>(rooms.size());
  rep.lmvgs_per_category.assign(categories.size(), 0);

  RoomModel model;
  model.categories = categories;
  model.laser_weight = options.laser_weight;

  // 1. Vocabulary (layers 2, 3) from a stride of the training scans.
  tell("vocabulary", 0.0);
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

  if (stop()) return kCancelled;
  // 2. LMVGs, one per short tour, rooms in parallel.
  std::vector<std::vector<lmvg::Graph>> room_graphs(rooms.size());
  std::vector<Status> room_status(rooms.size());
  std::mutex progress_mutex;
  int rooms_done = 0;
  if (!model.vocabulary.empty()) {
    ParallelFor(pool, rooms.size(), [&](std::size_t r) {
      if (stop()) return;
      auto tours = laser::BuildSessionLmvgs(*rooms[r].session, model.vocabulary,
                                            options.runtime.pipeline);
      if (!tours.ok()) {
        room_status[r] = tours.status().WithContext("room " + rooms[r].session->session_id);
        return;
      }
      for (auto& t : *tours) room_graphs[r].push_back(std::move(t.graph));
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++rooms_done;
      tell("lmvg", 0.05 + 0.35 * rooms_done / static_cast<double>(rooms.size()));
    });
    for (const Status& s : room_status) RC_RETURN_IF_ERROR(s);
  }
  if (stop()) return kCancelled;
  std::vector<lmvg::Graph> graphs;
  std::vector<CategoryId> graph_labels;
  for (std::size_t r = 0; r < rooms.size(); ++r) {
    for (auto& g : room_graphs[r]) {
      graphs.push_back(std::move(g));
      graph_labels.push_back(rooms[r].category);
      ++rep.lmvgs_per_category[rooms[r].category];
    }
  }
  rep.lmvgs = static_cast<int>(graphs.size());

  // 3. Laser dictionary. Every category needs LMVGs; otherwise laser is off.
  const bool laser_complete =
      std::all_of(rep.lmvgs_per_category.begin(), rep.lmvgs_per_category.end(),
                  [](int n) { return n > 0; });
  if (!graphs.empty() && !laser_complete) {
    log->warn("some categories have no LMVG: the model has no laser modality");
  }
  if (laser_complete) {
    tell("laser dictionary", 0.4);
    RC_ASSIGN_OR_RETURN(auto fast, matching::MakeFastMatcher(options.runtime.matching));
    matching::BatchMatcher batch(std::shared_ptr<const matching::GraphMatcher>(std::move(fast)),
                                 options.runtime.batch, nullptr);
    std::vector<matching::HashedGraph> hashed;
    for (const auto& g : graphs) hashed.push_back(matching::Hashed(g));
    RC_ASSIGN_OR_RETURN(
        auto psi, learning::FunctionAffinityProvider::Create(
                      static_cast<int>(graphs.size()),
                      [&](learning::ElementId a, learning::ElementId b) -> Result<double> {
                        if (stop()) return kCancelled;
                        return batch.Psi(hashed[a], hashed[b]);
                      },
                      {}, pool));
    RC_ASSIGN_OR_RETURN(auto members, Members(graph_labels, categories));
    RC_ASSIGN_OR_RETURN(auto exemplars,
                        SelectDictionary(options.method, *psi, members, options, false, pool));
    for (int c = 0; c < exemplars.num_categories(); ++c) {
      for (learning::ElementId id : exemplars.members[c]) {
        model.laser_exemplars.push_back(graphs[id]);
        model.laser_categories.push_back(c);
      }
    }
    rep.laser_exemplars = static_cast<int>(model.laser_exemplars.size());
  }

  if (stop()) return kCancelled;
  // 4. Vision parts: per image, features of its filtered regions.
  tell("vision parts", 0.6);
  RC_ASSIGN_OR_RETURN(auto extractor, vision::CreateFeatureExtractor(options.runtime.features));
  model.feature_extractor = extractor->name();
  RC_ASSIGN_OR_RETURN(auto parts_extractor, vision::VisionPartExtractor::Create(
                                                options.runtime.vision, std::move(extractor)));
  struct ImageJob {
    const sensor::Image* image;
    CategoryId category;
  };
  std::vector<ImageJob> jobs;
  for (const TrainingRoom& r : rooms) {
    const int n = std::min<int>(static_cast<int>(r.session->images.size()),
                                options.max_images_per_room);
    for (int i = 0; i < n; ++i) jobs.push_back({&r.session->images[i], r.category});
  }
  std::vector<vision::FeatureMatrix> image_features(jobs.size());
  std::vector<Status> image_status(jobs.size());
  int images_done = 0;
  ParallelFor(pool, jobs.size(), [&](std::size_t i) {
    if (stop()) return;
    auto parts = parts_extractor.Extract(vision::ViewOf(*jobs[i].image));
    if (!parts.ok()) {
      image_status[i] = parts.status().WithContext("training image " + std::to_string(i));
      return;
    }
    image_features[i] = std::move(parts->features);
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++images_done;
    tell("vision parts", 0.6 + 0.25 * images_done / static_cast<double>(jobs.size()));
  });
  for (const Status& s : image_status) RC_RETURN_IF_ERROR(s);
  if (stop()) return kCancelled;
  rep.images = static_cast<int>(jobs.size());

  std::vector<std::vector<float>> part_vectors;
  std::vector<CategoryId> part_labels;
  std::vector<int64_t> part_image;
  std::vector<int> parts_per_category(categories.size(), 0);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto& f = image_features[i];
    for (int r = 0; r < f.rows(); ++r) {
      part_vectors.emplace_back(f.row(r).data(), f.row(r).data() + f.cols());
      part_labels.push_back(jobs[i].category);
      part_image.push_back(static_cast<int64_t>(i));
      ++parts_per_category[jobs[i].category];
    }
  }
  rep.vision_parts = static_cast<int>(part_vectors.size());
  const bool vision_complete = std::all_of(parts_per_category.begin(), parts_per_category.end(),
                                           [](int n) { return n > 0; });
  if (!part_vectors.empty() && !vision_complete) {
    log->warn("some categories have no image: the model has no vision modality");
  }

  // 5. Vision dictionary and temperature.
  if (vision_complete) {
    tell("vision dictionary", 0.85);
    RC_ASSIGN_OR_RETURN(auto psi, learning::VectorAffinityProvider::Create(part_vectors));
    RC_ASSIGN_OR_RETURN(auto members, Members(part_labels, categories));
    RC_ASSIGN_OR_RETURN(auto exemplars,
                        SelectDictionary(options.method, *psi, members, options, true, pool));
    const int dim = static_cast<int>(part_vectors[0].size());
    model.vision.categories = categories;
    model.vision.exemplars.resize(categories.size());
    model.vision.sources.resize(categories.size());
    for (int c = 0; c < categories.size(); ++c) {
      auto& rows = model.vision.exemplars[c];
      rows.resize(static_cast<int>(exemplars.members[c].size()), dim);
      for (std::size_t j = 0; j < exemplars.members[c].size(); ++j) {
        const auto id = exemplars.members[c][j];
        for (int d = 0; d < dim; ++d) rows(static_cast<int>(j), d) = part_vectors[id][d];
        model.vision.sources[c].push_back(part_image[id]);
      }
      rep.vision_exemplars += static_cast<int>(exemplars.members[c].size());
    }
    // τ: each training part scored against the dictionary without the
    // exemplars of its own image, so its own copy cannot make τ look perfect.
    Eigen::MatrixXf best(static_cast<int>(part_vectors.size()), categories.size());
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      if (image_features[i].rows() == 0) continue;
      RC_ASSIGN_OR_RETURN(Eigen::MatrixXf rows,
                          vision::BestCategoryAffinities(image_features[i], model.vision,
                                                         static_cast<int64_t>(i)));
      int first = 0;
      for (std::size_t j = 0; j < i; ++j) first += static_cast<int>(image_features[j].rows());
      best.block(first, 0, rows.rows(), rows.cols()) = rows;
    }
    RC_ASSIGN_OR_RETURN(auto calibration, vision::CalibrateTemperature(best, part_labels));
    model.vision.temperature = calibration.temperature;
    model.vision.sources.clear();  // only needed for calibration
    rep.temperature = calibration.temperature;
  }
  tell("done", 1.0);
  if (!model.has_laser() && !model.has_vision()) {
    return FailedPreconditionError(
        "training produced no dictionary: every category needs at least one LMVG (tours of "
        "enough scans) or one image");
  }
  log->info("trained: {} rooms, {} LMVGs → {} laser exemplars, {} parts of {} images → {} "
            "vision exemplars (τ = {:.4g})",
            rep.rooms, rep.lmvgs, rep.laser_exemplars, rep.vision_parts, rep.images,
            rep.vision_exemplars, rep.temperature);
  return model;
}

}  // namespace roomcat::categorize
