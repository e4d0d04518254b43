#include "core/baselines/room_classifier.h"

#include "core/baselines/hoc_svm.h"
#include "core/baselines/mozos_adaboost.h"

namespace roomcat::baselines {

std::vector<std::string> BaselineNames() {
  return {"mozos-adaboost", "hoc-svm"};
}

Result<std::unique_ptr<RoomClassifier>> MakeBaseline(std::string_view name) {
  if (name == "mozos-adaboost") return MakeMozosAdaBoost(MozosOptions{});
  if (name == "hoc-svm") return MakeHocSvm(HocOptions{});
  std::string known;
  for (const auto& n : BaselineNames())
    known += (known.empty() ? "" : ", ") + n;
  return InvalidArgumentError("unknown baseline '" + std::string(name) +
                              "' (known: " + known + ")");
}

}  // namespace roomcat::baselines
