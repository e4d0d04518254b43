#ifndef ROOMCAT_CORE_EVAL_FEATURES_H_
#define ROOMCAT_CORE_EVAL_FEATURES_H_

// What every fold of an experiment reuses, computed once per dataset and
// persisted in the cache directory (SPEC §11): the laser part vocabulary and
// each room's LMVGs (one per short tour), and each room's vision parts (CNN
// or built-in features of the filtered regions of its images).
//
// The laser vocabulary (layers 2, 3) is learned once from a stride of ALL
// rooms' scans, without labels: sHoP parts are category-independent and
// unsupervised (paper §3.1), and one vocabulary is what lets every fold share
// one set of LMVGs and one ψ matrix. The test room's scans therefore take a
// small, label-free part in the vocabulary (reported wherever figures are).
//
// Cache files are written whole to a temporary name and renamed, so an
// interrupted build leaves either the previous file or none.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "core/common/thread_pool.h"
#include "core/laser/pipeline.h"
#include "core/laser/vocabulary.h"
#include "core/lmvg/lmvg.h"
#include "core/vision/feature_extractor.h"
#include "core/vision/vision_parts.h"

namespace roomcat::eval {

// (stage, done, total)
using StageProgress = std::function<void(std::string_view, int64_t, int64_t)>;

struct LaserFeatureOptions {
  laser::PipelineOptions
      pipeline;  // tour length N, LMVG down-sampling (SPEC §5, §6)
  laser::VocabularyOptions vocabulary;  // layer-2/3 learning (SPEC §4)
  int vocabulary_scan_stride =
      5;  // every k-th scan of every room teaches the vocabulary
  Status Validate() const;
  // Everything that changes the graphs, as text (the cache fingerprint).
  std::string Describe() const;
};

struct LaserFeatures {
  laser::Vocabulary vocabulary;
  std::vector<std::vector<lmvg::Graph>>
      rooms;  // per room, one LMVG per short tour
};

// `room_dirs` in dataset order. Reads `cache_file` when it exists and was
// made from the same rooms and options; else builds (rooms in parallel) and
// writes it. An empty path disables the cache.
Result<LaserFeatures> LoadOrBuildLaserFeatures(
    const std::vector<std::filesystem::path>& room_dirs,
    const LaserFeatureOptions& options, const std::filesystem::path& cache_file,
    ThreadPool* pool, const StageProgress& progress = nullptr);

struct VisionFeatureOptions {
  vision::VisionPipelineOptions pipeline;  // proposals and filters (SPEC §8)
  vision::FeatureExtractorOptions
      features;                 // CNN (dnn.model_path set) or built-in
  int max_images_per_room = 5;  // first N images of each room (time bound)
  Status Validate() const;
  std::string Describe() const;
};

struct VisionFeatures {
  std::string extractor;  // FeatureExtractor::name()
  // rooms[r][i] = the parts (one feature row per region) of image i of room r.
  std::vector<std::vector<vision::FeatureMatrix>> rooms;
};

Result<VisionFeatures> LoadOrBuildVisionFeatures(
    const std::vector<std::filesystem::path>& room_dirs,
    const VisionFeatureOptions& options,
    const std::filesystem::path& cache_file, ThreadPool* pool,
    const StageProgress& progress = nullptr);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_FEATURES_H_
