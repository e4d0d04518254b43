#include "core/eval/experiments/experiment.h"

#include <algorithm>
#include <array>
#include <sstream>

namespace roomcat::eval {
namespace {

struct Named {
  Experiment kind;
  std::string_view name;
  std::string_view help;  // lines separated by '\n'
};

constexpr std::array<Named, 7> kExperimentNames = {{
    {Experiment::kTourLength, "tour-length", "laser MCABE for each short-tour length (Table 2)"},
    {Experiment::kDictionary, "dictionary",
     "greedy / AP / MCABE laser dictionaries (Table 3) and the\n"
     "vision dictionaries of --vision-methods (Table 5;\n"
     "default greedy: AP and MCABE are learned once per fold,\n"
     "so pair them with few folds, e.g. --folds flat:10)"},
    {Experiment::kFusion, "fusion",
     "laser, vision, fused (Tables 6, 7), the w sweep (Fig. 14),\n"
     "w by inner cross-validation, confidence box plots (Fig. 15),\n"
     "and the inner-CV answer with a recall balance fitted\n"
     "after the pool (not in the paper)"},
    {Experiment::kBaselines, "baselines", "Mozos-style AdaBoost and HoC + linear SVM (Table 4)"},
    {Experiment::kNormalization, "normalization",
     "laser MCABE under each ψ normalisation (product, min)\n"
     "with and without the per-category calibration of eq. (8);\n"
     "the a-priori variant (--a-priori-variant, default\n"
     "product) and the variant chosen per fold by inner CV\n"
     "(tours of the first --tour-lengths value, else 225);\n"
     "--variants LIST compares others, e.g. product,product+best"},
    {Experiment::kSeparability, "separability",
     "the laser features without dictionary or vote: mean ψ\n"
     "between categories and cross-validated 1-nearest\n"
     "neighbour on ψ and on LMVG size alone; MCABE with the\n"
     "eq. (8) mean vote and the best-exemplar vote, each\n"
     "without and with the shape term; shape alone (diagnostic)"},
    {Experiment::kService, "service",
     "through the wire: a dictionary trained per fold, a real\n"
     "roomcatd, every test room through Session (its own\n"
     "options: roomcat eval --experiment service --help)"},
}};

// Column of the first help line, and the indent of the rest.
constexpr std::size_t kHelpIndent = 4, kHelpColumn = 17;

}  // namespace

std::string_view ExperimentName(Experiment e) {
  for (const Named& n : kExperimentNames) {
    if (n.kind == e) return n.name;
  }
  return "?";
}

std::string ExperimentNameList() {
  std::string out;
  for (const Named& n : kExperimentNames) {
    if (!out.empty()) out += ", ";
    out += n.name;
  }
  return out;
}

std::string ExperimentHelp() {
  std::ostringstream out;
  for (const Named& n : kExperimentNames) {
    out << std::string(kHelpIndent, ' ') << n.name
        << std::string(std::max<std::size_t>(2, kHelpColumn - kHelpIndent - n.name.size()), ' ');
    std::string_view rest = n.help;
    for (bool first = true; !rest.empty(); first = false) {
      const std::size_t end = std::min(rest.find('\n'), rest.size());
      if (!first) out << std::string(kHelpColumn, ' ');
      out << rest.substr(0, end) << "\n";
      rest.remove_prefix(std::min(end + 1, rest.size()));
    }
  }
  return out.str();
}

Result<Experiment> ParseExperiment(std::string_view name) {
  for (const Named& n : kExperimentNames) {
    if (n.name == name) return n.kind;
  }
  return InvalidArgumentError("unknown experiment '" + std::string(name) + "' (" +
                              ExperimentNameList() + ")");
}

}  // namespace roomcat::eval
