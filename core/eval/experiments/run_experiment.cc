#include "core/eval/experiments/run_experiment.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "core/eval/experiments/experiment_support.h"

namespace roomcat::eval {
namespace {

// The experiments' shared trainer options: the defaults, seeded by --seed.
categorize::TrainerOptions TrainerFor(const ExperimentOptions& args) {
  categorize::TrainerOptions trainer;
  trainer.laser_mcabe.seed = args.seed;
  trainer.ap.seed = args.seed;
  trainer.vision_batching.seed = args.seed;
  trainer.vision_batching.mcabe.seed = args.seed;
  if (args.vision_batch_size) trainer.vision_batching.batch_size = *args.vision_batch_size;
  return trainer;
}

Status ServiceRefused() {
  return FailedPreconditionError(
      "the service experiment needs gRPC and a roomcatd: the client runs it "
      "(client/service_eval.h)");
}

Result<ExperimentReport> Dispatch(const ExperimentContext& ctx) {
  switch (ctx.args.experiment) {
    case Experiment::kDictionary:
      return RunDictionary(ctx);
    case Experiment::kTourLength:
      return RunTourLength(ctx);
    case Experiment::kFusion:
      return RunFusion(ctx);
    case Experiment::kNormalization:
      return RunNormalization(ctx);
    case Experiment::kSeparability:
      return RunSeparability(ctx);
    case Experiment::kBaselines:
      return RunBaselines(ctx);
    case Experiment::kService:
      break;
  }
  return ServiceRefused();
}

}  // namespace

Result<ExperimentReport> RunExperiment(const ExperimentOptions& options,
                                       const ExperimentHooks& hooks) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (options.experiment == Experiment::kService) return ServiceRefused();
  ExperimentOptions args = options;
  if (args.cache.empty()) args.cache = args.out / "cache";
  const CategorySet& categories = CategorySet::Default();
  RC_ASSIGN_OR_RETURN(const Rooms rooms, LoadRooms(args, categories));
  std::error_code ec;
  std::filesystem::create_directories(args.out, ec);
  if (ec) return InternalError("cannot create " + args.out.string() + ": " + ec.message());
  // The calling thread works too: threads - 1 pool workers.
  ThreadPool pool({.num_threads = std::max(1, args.threads - 1)});
  const categorize::TrainerOptions trainer = TrainerFor(args);
  return Dispatch({args, hooks, rooms, categories, trainer, &pool});
}

}  // namespace roomcat::eval
