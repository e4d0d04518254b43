#ifndef ROOMCAT_CLIENT_EVAL_COMMAND_H_
#define ROOMCAT_CLIENT_EVAL_COMMAND_H_

// roomcat eval --dataset DIR --experiment NAME --out REPORT_DIR ...: the
// paper's experiments (SPEC §11, issue 8) with cross-validation over a
// dataset, reports in markdown + SVG.

#include <string>
#include <vector>

namespace roomcat::client {

int RunEvalCommand(const std::vector<std::string>& args);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_EVAL_COMMAND_H_
