#include "client/eval_command.h"

#include <iostream>
#include <limits>
#include <sstream>

#include "client/eval_summary_command.h"
#include "client/parse_number.h"
#include "client/progress.h"
#include "client/vision_model.h"
#include "core/eval/experiments/experiment.h"
#include "core/eval/experiments/experiment_options.h"
#include "core/eval/experiments/run_experiment.h"

namespace roomcat::client {
namespace {

using categorize::DictionaryMethod;

// The usage around the experiments' list, which eval::ExperimentHelp() gives.
constexpr char kUsageHead[] =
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
    "  Experiments (paper §7, SPEC §11):\n";
constexpr char kUsageTail[] =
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

std::string Usage() { return kUsageHead + eval::ExperimentHelp() + kUsageTail; }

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

// The experiments' progress as the CLI's bars on stderr.
class BarReporter : public eval::ProgressReporter {
 public:
  explicit BarReporter(std::string label) : bar_(std::move(label)) {}
  void Update(double fraction, std::string_view detail) override { bar_.Update(fraction, detail); }
  void Done(std::string_view detail) override { bar_.Done(detail); }

 private:
  ProgressBar bar_;
};

eval::ExperimentHooks CliHooks() {
  eval::ExperimentHooks hooks;
  hooks.progress = [](std::string label) -> std::unique_ptr<eval::ProgressReporter> {
    return std::make_unique<BarReporter>(std::move(label));
  };
  hooks.resolve_vision_model = [](const std::string& model) {
    VisionModelArgs vm;
    vm.model = model;
    return ResolveVisionModel(vm);
  };
  return hooks;
}

}  // namespace

int RunEvalCommand(const std::vector<std::string>& argv) {
  if (!argv.empty() && argv[0] == "summarize") {
    return RunEvalSummarizeCommand(
        std::vector<std::string>(argv.begin() + 1, argv.end()));
  }
  eval::ExperimentOptions args;
  std::string experiment;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << Usage();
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
      std::cerr << "roomcat eval: " << a << " needs a value\n" << Usage();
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
      experiment = v;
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
      args.laser_balance_std_penalty_given = true;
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
      args.laser_vote_given = true;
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
      args.vision_methods_given = true;
    } else {
      std::cerr << "roomcat eval: bad argument '" << a << " " << v << "'\n"
                << Usage();
      return 2;
    }
  }
  if (args.dataset.empty() || args.out.empty() || experiment.empty()) {
    std::cerr << Usage();
    return 2;
  }
  if (args.cache.empty()) args.cache = args.out / "cache";
  auto kind = eval::ParseExperiment(experiment);
  if (!kind.ok()) {
    std::cerr << "roomcat eval: " << kind.status().message() << "\n";
    return 2;
  }
  args.experiment = *kind;
  if (args.experiment == eval::Experiment::kService) {
    // main.cc hands it to client/service_eval.h when that is built.
    std::cerr << "roomcat eval: --experiment service is not built into this roomcat "
                 "(it needs the client library and roomcatd)\n";
    return 2;
  }
  // Options that an experiment would ignore are refused, not dropped.
  if (Status v = args.Validate(); !v.ok()) {
    std::cerr << "roomcat eval: " << v.message() << "\n";
    return 2;
  }
  auto report = eval::RunExperiment(args, CliHooks());
  if (!report.ok()) {
    std::cerr << "roomcat eval: " << report.status().ToString() << "\n";
    return 1;
  }
  std::cout << report->markdown;
  return 0;
}

}  // namespace roomcat::client
