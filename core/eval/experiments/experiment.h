#ifndef ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_H_
#define ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_H_

// The experiments of `roomcat eval` (paper §7, SPEC §11) by name. One list
// (kExperimentNames in experiment.cc) feeds the parser, the help text and the
// error message, so a new experiment is named in one place.

#include <string>
#include <string_view>

#include "core/common/status.h"

namespace roomcat::eval {

enum class Experiment {
  kTourLength,
  kDictionary,
  kFusion,
  kBaselines,
  kNormalization,
  kSeparability,
  // Through the wire: trains per fold and serves with a real roomcatd. It
  // needs gRPC, so the client runs it (client/service_eval.h); RunExperiment
  // refuses it.
  kService,
};

// "tour-length", "dictionary", … as `--experiment` spells them.
std::string_view ExperimentName(Experiment e);

// Every name, comma separated, in the enum's order.
std::string ExperimentNameList();

// The help text's list: per experiment, its name and what it measures.
std::string ExperimentHelp();

// INVALID_ARGUMENT "unknown experiment 'X' (tour-length, …)" for a name
// not in the list.
Result<Experiment> ParseExperiment(std::string_view name);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_H_
