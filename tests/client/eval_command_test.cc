// `roomcat eval` end to end on a tiny generated dataset (issue 8): the
// command builds features, cross-validates, writes its report, and a second
// run reads every ψ pair back from the cache instead of matching again.

#include "client/eval_command.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/sim/dataset_builder.h"
#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// testing::BuildTinyDataset's 12 rooms; a failed build fails the test.
fs::path TinyDataset(const fs::path& root, int seed = 3) {
  auto built = testing::BuildTinyDataset(root, static_cast<uint64_t>(seed));
  EXPECT_TRUE(built.ok()) << built.status().ToString();
  return built.ok() ? *built : root / "dataset";
}

std::vector<fs::path> PsiFiles(const fs::path& cache) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(cache)) {
    if (e.path().filename().string().rfind("psi-", 0) == 0)
      out.push_back(e.path());
  }
  return out;
}

TEST(EvalCommandTest, NormalizationReportsHonestFiguresAndReusesTheCache) {
  testing::TempDir dir;
  const fs::path data = TinyDataset(dir.path());
  const fs::path out = dir.path() / "report", cache = dir.path() / "cache";
  const std::vector<std::string> args = {"--dataset",
                                         data.string(),
                                         "--experiment",
                                         "normalization",
                                         "--out",
                                         out.string(),
                                         "--cache-dir",
                                         cache.string(),
                                         "--tour-lengths",
                                         "40",
                                         "--no-vision",
                                         "--threads",
                                         "1",
                                         "--inner-folds",
                                         "3"};
  ASSERT_EQ(RunEvalCommand(args), 0);
  const std::string report = ReadAll(out / "report.md");
  EXPECT_NE(report.find("## Honest figures"), std::string::npos) << report;
  EXPECT_NE(report.find("a priori: product"), std::string::npos);
  EXPECT_NE(report.find("inner CV"), std::string::npos);
  for (const char* v : {"product", "min", "product+cal", "min+cal"})
    EXPECT_TRUE(fs::exists(out / ("laser_" + std::string(v) + ".svg"))) << v;
  EXPECT_TRUE(fs::exists(out / "predictions.tsv"));
  // The cached ψ is the product normalisation of the cached score.
  EXPECT_NE(report.find("by at most 0."), std::string::npos);
  const auto files = PsiFiles(cache);
  ASSERT_EQ(files.size(), 1u);
  const auto size = fs::file_size(files[0]);

  // Second run: same answer, nothing matched again, the cache unchanged.
  const fs::path out2 = dir.path() / "report2";
  std::vector<std::string> again = args;
  again[5] = out2.string();
  ASSERT_EQ(RunEvalCommand(again), 0);
  const std::string report2 = ReadAll(out2 / "report.md");
  EXPECT_NE(report2.find("(0 computed now)"), std::string::npos) << report2;
  EXPECT_EQ(fs::file_size(files[0]), size);
  EXPECT_EQ(ReadAll(out / "predictions.tsv"),
            ReadAll(out2 / "predictions.tsv"));
}

// RunEvalCommand's exit code, with what it wrote to stderr in `err`.
int RunCapturingErrors(const std::vector<std::string>& args, std::string* err) {
  std::ostringstream captured;
  std::streambuf* old = std::cerr.rdbuf(captured.rdbuf());
  const int rc = RunEvalCommand(args);
  std::cerr.rdbuf(old);
  *err = captured.str();
  return rc;
}

TEST(EvalCommandTest, SeparabilityReportsTheShapeTermAndShapeAlone) {
  testing::TempDir dir;
  const fs::path data = TinyDataset(dir.path());
  const fs::path out = dir.path() / "report";
  ASSERT_EQ(RunEvalCommand({"--dataset", data.string(), "--experiment", "separability",
                            "--out", out.string(), "--tour-lengths", "40", "--no-vision",
                            "--threads", "1", "--laser-temperature"}),
            0);
  const std::string report = ReadAll(out / "report.md");
  EXPECT_NE(report.find("## LMVG shape per category"), std::string::npos) << report;
  EXPECT_NE(report.find("shape alone (Gaussian per category)"), std::string::npos);
  EXPECT_NE(report.find("MCABE, best vote + τ + shape"), std::string::npos);
  EXPECT_NE(report.find("MCABE, mean vote + τ |"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "shape_only.svg"));
  const std::string tsv = ReadAll(out / "predictions.tsv");
  EXPECT_NE(tsv.find("mcabe_best_shape_map"), std::string::npos) << tsv.substr(0, 400);
}

TEST(EvalCommandTest, TheLaserBalanceStdPenaltyIsReportedWithTheBalance) {
  testing::TempDir dir;
  const fs::path data = TinyDataset(dir.path());
  const fs::path out = dir.path() / "report";
  ASSERT_EQ(RunEvalCommand({"--dataset", data.string(), "--experiment", "dictionary",
                            "--methods", "mcabe", "--out", out.string(), "--tour-lengths", "40",
                            "--no-vision", "--threads", "1", "--laser-balance",
                            "--laser-balance-std-penalty", "2.5"}),
            0);
  const std::string report = ReadAll(out / "report.md");
  EXPECT_NE(report.find("maximize their mean recall minus 2.5 × the Std of their recalls"),
            std::string::npos)
      << report;
}

TEST(EvalCommandTest, KFoldsLearnTheVisionDictionariesOncePerFold) {
  testing::TempDir dir;
  sim::DatasetBuildOptions o;
  o.preset = "procedural";
  o.seed = 4;
  o.out = dir.path() / "dataset";
  o.images = "generated";
  o.min_images = o.max_images = 1;
  o.rooms_per_category = 3;
  o.threads = 1;
  o.simulation.min_tours = o.simulation.max_tours = 1;
  o.simulation.tour.scans_per_tour = 40;
  ASSERT_TRUE(sim::BuildDataset(o).ok());
  const fs::path out = dir.path() / "report";
  ASSERT_EQ(RunEvalCommand({"--dataset", o.out.string(), "--experiment", "dictionary",
                            "--methods", "mcabe", "--vision-methods", "greedy,ap,mcabe",
                            "--vision-model", "builtin", "--folds", "room:3", "--seed", "2",
                            "--fold-seed", "5", "--vision-batch-size", "60",
                            "--out", out.string(), "--tour-lengths", "40", "--threads", "2"}),
            0);
  const std::string report = ReadAll(out / "report.md");
  EXPECT_NE(report.find("3 folds by room (fold seed 5); seed 2;"), std::string::npos) << report;
  for (const char* m : {"greedy", "ap", "mcabe"}) {
    EXPECT_NE(report.find("| vision " + std::string(m) + " |"), std::string::npos) << m;
    EXPECT_TRUE(fs::exists(out / ("vision_" + std::string(m) + ".svg"))) << m;
  }
  EXPECT_NE(report.find("### Vision, mcabe ("), std::string::npos) << report;
  EXPECT_NE(report.find(" exemplars per fold, batches of 60)"), std::string::npos) << report;
  EXPECT_NE(report.find("Exemplars per fold by category: LR "), std::string::npos) << report;
  EXPECT_NE(report.find(" exemplars per fold; "), std::string::npos);
  const std::string tsv = ReadAll(out / "predictions.tsv");
  EXPECT_NE(tsv.find("vision_ap"), std::string::npos) << tsv.substr(0, 400);
}

// The fold of each room (predictions.tsv's flat_group column) under K folds.
std::vector<std::string> FoldColumn(const fs::path& tsv) {
  std::istringstream in(ReadAll(tsv));
  std::vector<std::string> folds;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string room, fold;
    std::getline(cells, room, '\t');
    std::getline(cells, fold, '\t');
    folds.push_back(room + "@" + fold);
  }
  return folds;
}

// --fold-seed must reach the deal, not only the report's header: the folds
// follow --fold-seed and ignore --seed, and without it they follow --seed.
TEST(EvalCommandTest, FoldSeedDealsTheFoldsAndSeedAloneDoesNot) {
  testing::TempDir dir;
  const fs::path data = TinyDataset(dir.path());
  const fs::path cache = dir.path() / "cache";
  auto folds_of = [&](const std::string& name, std::vector<std::string> seeds) {
    const fs::path out = dir.path() / name;
    std::vector<std::string> args = {"--dataset", data.string(), "--experiment", "tour-length",
                                     "--tour-lengths", "40", "--no-vision", "--folds", "room:3",
                                     "--cache-dir", cache.string(), "--threads", "1",
                                     "--out", out.string()};
    args.insert(args.end(), seeds.begin(), seeds.end());
    EXPECT_EQ(RunEvalCommand(args), 0) << name;
    return FoldColumn(out / "predictions.tsv");
  };
  const auto a = folds_of("a", {"--seed", "2", "--fold-seed", "5"});
  const auto b = folds_of("b", {"--seed", "3", "--fold-seed", "5"});
  const auto c = folds_of("c", {"--seed", "2", "--fold-seed", "6"});
  const auto d = folds_of("d", {"--seed", "5"});
  ASSERT_EQ(a.size(), 12u);
  EXPECT_EQ(a, b) << "--seed moved the folds although --fold-seed was given";
  EXPECT_NE(a, c) << "--fold-seed 5 and 6 dealt the same folds";
  EXPECT_EQ(a, d) << "without --fold-seed the folds must follow --seed";
}

TEST(EvalCommandTest, OptionsAnExperimentWouldIgnoreAreRefusedByName) {
  const std::vector<std::string> base = {"--dataset", "x", "--out", "y"};
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--experiment", "dictionary", "--laser-vote", "max"}, "max"},
      {{"--experiment", "normalization", "--variants", "product,bogus"}, "bogus"},
      {{"--experiment", "normalization", "--variants", ","}, "at least one variant"},
      {{"--experiment", "separability", "--laser-vote", "best"},
       "--laser-vote does not apply to --experiment separability"},
      {{"--experiment", "normalization", "--laser-vote", "best"}, "--variants"},
      {{"--experiment", "baselines", "--laser-shape"}, "--laser-shape does not apply"},
      {{"--experiment", "baselines", "--laser-temperature"}, "--laser-temperature"},
      {{"--experiment", "separability", "--laser-shape"}, "--laser-shape does not apply"},
      {{"--experiment", "dictionary", "--variants", "product"}, "--variants does not apply"},
      {{"--experiment", "baselines", "--laser-balance"}, "--laser-balance does not apply"},
      {{"--experiment", "normalization", "--laser-balance"}, "dictionary, tour-length and fusion"},
      {{"--experiment", "dictionary", "--laser-balance-std-penalty", "1"},
       "--laser-balance-std-penalty needs --laser-balance"},
      {{"--experiment", "dictionary", "--laser-balance", "--laser-balance-std-penalty", "-1"},
       "bad argument '--laser-balance-std-penalty -1'"},
      {{"--experiment", "dictionary", "--laser-balance", "--laser-balance-std-penalty", "inf"},
       "bad argument '--laser-balance-std-penalty inf'"},
      {{"--experiment", "fusion", "--vision-methods", "ap"},
       "--vision-methods does not apply to --experiment fusion"},
      {{"--experiment", "dictionary", "--vision-methods", "mcabe", "--no-vision"},
       "--vision-methods and --no-vision contradict"},
      {{"--experiment", "dictionary", "--vision-methods", "kmeans"}, "'kmeans'"},
      {{"--experiment", "dictionary", "--vision-methods", ","}, "at least one of greedy"},
      {{"--experiment", "dictionary", "--folds", "flat:1"}, "'flat:1' must be an integer ≥ 2"},
      {{"--experiment", "dictionary", "--folds", "flats"}, "unknown fold scheme 'flats'"},
      {{"--experiment", "dictionary", "--fold-seed", "3"}, "--fold-seed needs K folds"},
      {{"--experiment", "dictionary", "--vision-batch-size", "4000"},
       "--vision-batch-size needs --experiment dictionary with --vision-methods including mcabe"},
      {{"--experiment", "fusion", "--vision-batch-size", "4000"}, "only vision MCABE is batched"},
      {{"--experiment", "dictionary", "--vision-methods", "mcabe", "--vision-batch-size", "4"},
       "--vision-batch-size 4: a batch must hold a part of each of the 6 categories"},
      {{"--experiment", "dictionary", "--vision-methods", "mcabe", "--vision-batch-size", "0"},
       "bad argument '--vision-batch-size 0'"},
      {{"--experiment", "dictionary", "--folds", "flat", "--fold-seed", "3"},
       "--fold-seed needs K folds"},
      {{"--experiment", "dictionary", "--folds", "flat:3", "--fold-seed", "-1"},
       "bad argument '--fold-seed -1'"},
  };
  for (const auto& [extra, expected] : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    std::string err;
    EXPECT_EQ(RunCapturingErrors(args, &err), 2) << extra[1] << " " << extra.back();
    EXPECT_NE(err.find(expected), std::string::npos) << err;
  }
}

TEST(EvalCommandTest, BadArgumentsAreRefusedNamingTheProblem) {
  testing::TempDir dir;
  EXPECT_EQ(RunEvalCommand(
                {"--dataset", "x", "--out", "y", "--experiment", "nonsense"}),
            2);
  EXPECT_EQ(RunEvalCommand({"--dataset", "x"}), 2);  // no --out / --experiment
  // A dataset directory that is not one: a failure, not a crash.
  EXPECT_EQ(RunEvalCommand({"--dataset", (dir.path() / "none").string(),
                            "--out", (dir.path() / "o").string(),
                            "--experiment", "dictionary", "--no-vision"}),
            1);
}

// Two draws, each with a laser report and a baselines report, summarized:
// the baselines write their per-room answers too, and every configuration
// gets its per-draw figures, its spread and a pooled matrix.
TEST(EvalCommandTest, SummarizeJoinsTheReportsOfEachDrawAndAveragesOverDraws) {
  testing::TempDir dir;
  std::vector<std::string> draws;
  for (int seed : {3, 4}) {
    const fs::path root = dir.path() / ("s" + std::to_string(seed));
    const fs::path data = TinyDataset(root, seed);
    const std::vector<std::string> common = {"--dataset", data.string(), "--tour-lengths", "40",
                                             "--threads", "1", "--cache-dir",
                                             (root / "cache").string()};
    std::vector<std::string> laser = common, base = common;
    laser.insert(laser.end(), {"--experiment", "dictionary", "--methods", "mcabe",
                               "--no-vision", "--out", (root / "mcabe").string()});
    base.insert(base.end(), {"--experiment", "baselines", "--out",
                             (root / "baselines").string()});
    ASSERT_EQ(RunEvalCommand(laser), 0);
    ASSERT_EQ(RunEvalCommand(base), 0);
    const std::string tsv = ReadAll(root / "baselines" / "predictions.tsv");
    EXPECT_NE(tsv.find("mozos-adaboost_map"), std::string::npos) << tsv.substr(0, 300);
    EXPECT_NE(tsv.find("hoc-svm_map"), std::string::npos);
    draws.push_back((root / "mcabe").string() + "," + (root / "baselines").string());
  }
  const fs::path out = dir.path() / "summary";
  ASSERT_EQ(RunEvalCommand({"summarize", "--out", out.string(), draws[0], draws[1]}), 0);
  const std::string report = ReadAll(out / "report.md");
  EXPECT_NE(report.find("# Over 2 draws"), std::string::npos) << report;
  EXPECT_NE(report.find("| configuration | s3 | s4 |"), std::string::npos) << report;
  for (const char* run : {"mcabe/laser_mcabe", "baselines/mozos-adaboost", "baselines/hoc-svm"}) {
    EXPECT_NE(report.find(std::string("| ") + run + " | "), std::string::npos) << run;
    std::string file = std::string("pooled_") + run + ".svg";
    file[file.find('/')] = '_';
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  // 24 rooms pooled: every row of the three pooled matrices has 4 rooms.
  int rows_of_four = 0, rows = 0;
  std::istringstream lines(report.substr(report.find("## Pooled confusion matrices")));
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| ", 0) != 0 || line.find("**") == std::string::npos) continue;
    ++rows;
    if (line.size() > 4 && line.compare(line.size() - 4, 4, " 4 |") == 0) ++rows_of_four;
  }
  EXPECT_EQ(rows, 18) << report;
  EXPECT_EQ(rows_of_four, 18) << report;

  EXPECT_NE(report.find("## Against mcabe/laser_mcabe (paired by draw)"), std::string::npos);
  EXPECT_NE(report.find("| baselines/hoc-svm | "), std::string::npos);
  const fs::path out3 = dir.path() / "summary3";
  ASSERT_EQ(RunEvalCommand({"summarize", "--out", out3.string(), "--against",
                            "baselines/hoc-svm", draws[0], draws[1]}),
            0);
  EXPECT_NE(ReadAll(out3 / "report.md").find("## Against baselines/hoc-svm"), std::string::npos);
  std::string bad;
  EXPECT_EQ(RunCapturingErrors({"summarize", "--against", "hoc", draws[0], draws[1]}, &bad), 1);
  EXPECT_NE(bad.find("no configuration 'hoc' to compare against (known: mcabe/laser_mcabe,"),
            std::string::npos)
      << bad;

  // A draw that lacks one of the first draw's reports is refused by name,
  // and nothing is written.
  const fs::path out2 = dir.path() / "summary2";
  std::string err;
  const std::string only_laser = (dir.path() / "s4" / "mcabe").string();
  EXPECT_EQ(RunCapturingErrors({"summarize", "--out", out2.string(), draws[0], only_laser}, &err),
            1);
  EXPECT_NE(err.find("run 'baselines/mozos-adaboost' is in draw 's3' but not in 's4'"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(out2));
  // --out onto a report directory would overwrite its report.md: refused,
  // the report left as it was.
  const fs::path laser_report = dir.path() / "s3" / "mcabe" / "report.md";
  const std::string before = ReadAll(laser_report);
  EXPECT_EQ(RunCapturingErrors({"summarize", "--out", (dir.path() / "s3" / "mcabe").string(),
                                draws[0], draws[1]},
                               &err),
            2);
  EXPECT_NE(err.find("holds a predictions.tsv or report.md"), std::string::npos) << err;
  EXPECT_EQ(ReadAll(laser_report), before);
  // Usage errors: no draw, a report directory without predictions.
  EXPECT_EQ(RunCapturingErrors({"summarize"}, &err), 2);
  EXPECT_NE(err.find("no draw given"), std::string::npos) << err;
  EXPECT_EQ(RunCapturingErrors({"summarize", (dir.path() / "s3").string()}, &err), 1);
  EXPECT_NE(err.find("predictions.tsv"), std::string::npos) << err;
}

}  // namespace
}  // namespace roomcat::client
