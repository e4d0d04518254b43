// RunExperiment without argv: one small experiment on the tiny procedural
// dataset, its report returned and written, and the refusals that come
// before any room is read.

#include "core/eval/experiments/run_experiment.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::eval {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Counts the steps reported and their completions.
struct Counted : ProgressReporter {
  explicit Counted(int* done) : done_(done) {}
  void Update(double, std::string_view) override {}
  void Done(std::string_view) override { ++*done_; }
  int* done_;
};

TEST(RunExperimentTest, TourLengthOnTheTinyDatasetWritesTheReportItReturns) {
  testing::TempDir dir;
  auto data = testing::BuildTinyDataset(dir.path());
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  ExperimentOptions o;
  o.experiment = Experiment::kTourLength;
  o.dataset = *data;
  o.out = dir.path() / "report";
  o.tour_lengths = {40};
  o.tour_lengths_given = true;
  o.vision = false;
  o.threads = 1;
  o.folds.k = 3;
  o.seed = 2;
  int steps_done = 0;
  ExperimentHooks hooks;
  hooks.progress = [&](std::string) { return std::make_unique<Counted>(&steps_done); };
  hooks.resolve_vision_model = [](const std::string& model) -> Result<vision::FeatureExtractorOptions> {
    ADD_FAILURE() << "a laser experiment looked up the vision model " << model;
    return InternalError("not expected");
  };
  auto report = RunExperiment(o, hooks);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_NE(report->markdown.find("# Short-tour length (paper Table 2), laser MCABE"),
            std::string::npos)
      << report->markdown;
  EXPECT_NE(report->markdown.find("| 40 |"), std::string::npos) << report->markdown;
  EXPECT_EQ(ReadAll(o.out / "report.md"), report->markdown);
  const std::string tsv = ReadAll(o.out / "predictions.tsv");
  EXPECT_EQ(tsv.rfind("room\tflat_group\ttruth\ttour_40_map", 0), 0u) << tsv.substr(0, 200);
  EXPECT_TRUE(fs::exists(o.out / "tour_40.svg"));
  EXPECT_TRUE(fs::exists(o.out / "cache")) << "the cache defaults to out/cache";
  EXPECT_GE(steps_done, 3) << "LMVGs, ψ and the folds each report their end";
}

TEST(RunExperimentTest, InvalidOptionsAreRefusedBeforeAnyRoomIsRead) {
  testing::TempDir dir;
  ExperimentOptions o;
  o.experiment = Experiment::kBaselines;
  o.dataset = dir.path() / "no-such-dataset";
  o.out = dir.path() / "out";
  o.laser_shape = true;
  auto report = RunExperiment(o, {});
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(report.status().message().find("--laser-shape does not apply"), std::string::npos);
  EXPECT_FALSE(fs::exists(o.out)) << "nothing is written for a refused run";
}

TEST(RunExperimentTest, TheServiceExperimentIsLeftToTheClient) {
  ExperimentOptions o;
  o.experiment = Experiment::kService;
  auto report = RunExperiment(o, {});
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), StatusCode::kFailedPrecondition);
}

TEST(RunExperimentTest, AMissingDatasetIsAnErrorNotACrash) {
  testing::TempDir dir;
  ExperimentOptions o;
  o.experiment = Experiment::kDictionary;
  o.dataset = dir.path() / "none";
  o.out = dir.path() / "o";
  o.vision = false;
  EXPECT_FALSE(RunExperiment(o, {}).ok());
}

}  // namespace
}  // namespace roomcat::eval
