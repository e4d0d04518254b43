#ifndef ROOMCAT_SERVER_SESSION_HANDLER_H_
#define ROOMCAT_SERVER_SESSION_HANDLER_H_

// The Session stream (SPEC §12): a robot streams one room — start, scans,
// odometry, image chunks, end — and gets a progressive answer after each
// short tour's LMVG and each image, and a final answer after `end`.
//
// Network threads only parse, check and enqueue: every LMVG build, graph
// matching and vision extraction runs on the compute pool. A full pool
// answers RESOURCE_EXHAUSTED; bad input answers INVALID_ARGUMENT naming the
// message; per-session limits bound memory; beyond
// session_limits.max_active_sessions open streams a new one is refused with
// RESOURCE_EXHAUSTED.

#include <atomic>

#include <grpcpp/grpcpp.h>

#include "core/common/thread_pool.h"
#include "roomcat/v1/options.pb.h"
#include "roomcat/v1/service.grpc.pb.h"
#include "server/admission.h"
#include "server/fair_queue.h"
#include "server/auth.h"
#include "server/dictionary_registry.h"

namespace roomcat::server {

grpc::ServerBidiReactor<v1::SessionRequest, v1::SessionUpdate>* NewSessionReactor(
    grpc::CallbackServerContext* ctx, DictionaryRegistry* registry, FairQueue* compute,
    SessionAdmission* admission, const v1::ServerOptions& options, Caller caller,
    std::atomic<int>* active_sessions);

// Fills a Categorization from a room answer (shared with the one-shot RPC).
void FillCategorization(const categorize::RoomAnswer& answer, const CategorySet& categories,
                        double laser_weight, v1::Categorization* out);

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_SESSION_HANDLER_H_
