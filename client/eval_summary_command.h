#ifndef ROOMCAT_CLIENT_EVAL_SUMMARY_COMMAND_H_
#define ROOMCAT_CLIENT_EVAL_SUMMARY_COMMAND_H_

// roomcat eval summarize [--out DIR] [--against CONFIG] DRAW...: the figures of several
// dataset draws together (core/eval/summary.h). A DRAW is one or more
// report directories of `roomcat eval` on one dataset, comma-separated,
// optionally named: "seed4=runs/s4/best,runs/s4/baselines".

#include <string>
#include <vector>

namespace roomcat::client {

int RunEvalSummarizeCommand(const std::vector<std::string>& args);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_EVAL_SUMMARY_COMMAND_H_
