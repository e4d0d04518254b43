#ifndef ROOMCAT_CLIENT_SERVICE_EVAL_H_
#define ROOMCAT_CLIENT_SERVICE_EVAL_H_

// `roomcat eval --experiment service`: the accuracy a robot gets. Per fold
// (by flat), a dictionary is trained exactly as `roomcat train` trains it, a
// real roomcatd is started on loopback with a fresh store, the dictionary is
// imported and activated through the wire, and every test room is streamed
// through the Session RPC with the CLI's own client. The same dictionary is
// also run in process (ModelRuntime, as `Categorize` and the evaluation run
// it), so the report shows whether the two agree room by room.

#include <string>
#include <vector>

namespace roomcat::client {

// True when `args` (of `roomcat eval`) ask for this experiment.
bool IsServiceExperiment(const std::vector<std::string>& args);

int RunServiceEval(const std::vector<std::string>& args);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_SERVICE_EVAL_H_
