#include "server/service_impl.h"

#include <chrono>

#include "core/common/logging.h"
#include "core/sensor/sensor_proto.h"
#include "server/dictionary_handlers.h"
#include "server/session_handler.h"
#include "server/status_mapping.h"
#include "server/version.h"

namespace roomcat::server {
namespace {

grpc::ServerUnaryReactor* FinishUnary(grpc::CallbackServerContext* ctx,
                                      const grpc::Status& status) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

}  // namespace

const std::vector<RpcAvailability>& RpcTable() {
  static const std::vector<RpcAvailability>* const kTable = new std::vector<RpcAvailability>{
      {"Session", true, "streamed room sessions with progressive answers"},
      {"Categorize", true, "one-shot categorization of a recorded session"},
      {"UploadSession", true, "upload of labelled training sessions"},
      {"Retrain", true, "a new dictionary version from every stored session, progress streamed"},
      {"ListDictionaries", true, "list stored dictionary versions"},
      {"GetDictionary", true, "details of one dictionary version"},
      {"ExportDictionary", true, "chunked dictionary export"},
      {"ImportDictionary", true, "chunked, sha256-checked dictionary import"},
      {"ActivateDictionary", true, "activate a version (loaded before the old one is released)"},
      {"WatchDictionaries", true, "a stream of new and activated versions (fleet updates)"},
      {"GetServerInfo", true, "build version, active dictionary, live RPCs"},
  };
  return *kTable;
}

grpc::ServerBidiReactor<v1::SessionRequest, v1::SessionUpdate>*
RoomCategorizerService::Session(grpc::CallbackServerContext* ctx) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return new RejectedBidiReactor<v1::SessionRequest, v1::SessionUpdate>(ToGrpcStatus(caller.status()));
  return NewSessionReactor(ctx, context_->Registry(), context_->Fair(), context_->Admission(),
                           context_->Options(),
                           std::move(*caller), context_->ActiveSessions());
}

grpc::ServerUnaryReactor* RoomCategorizerService::Categorize(grpc::CallbackServerContext* ctx,
                                                             const v1::CategorizeRequest* request,
                                                             v1::Categorization* response) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return FinishUnary(ctx, ToGrpcStatus(caller.status()));
  if (request->session().start().robot_id().empty()) {
    // As for Session and UploadSession: bad input, before any permission.
    return FinishUnary(ctx, grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                         "session.start.robot_id is empty"));
  }
  auto active = context_->Registry()->Active();
  if (!active) {
    return FinishUnary(ctx, grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                                         "no dictionary is active: train or import one and "
                                         "activate it"));
  }
  auto session = std::make_shared<Result<sensor::RoomSession>>(
      sensor::FromProto(request->session()));
  if (!session->ok()) return FinishUnary(ctx, ToGrpcStatus(session->status()));
  if (const Status s = sensor::ValidateRoomSession(**session); !s.ok()) {
    return FinishUnary(ctx, ToGrpcStatus(s));
  }
  if (const Status s = caller->MaySpeakFor((*session)->robot_id, "the session"); !s.ok()) {
    return FinishUnary(ctx, ToGrpcStatus(s));
  }
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  // The network thread only enqueues; the pool computes (SPEC §12).
  const Status queued = context_->Compute()->TrySubmit([ctx, reactor, active, session, response] {
    if (ctx->IsCancelled()) {
      reactor->Finish(grpc::Status(grpc::StatusCode::CANCELLED, "cancelled before it ran"));
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    auto answer = categorize::CategorizeSession(*active->runtime, **session);
    if (!answer.ok()) {
      reactor->Finish(ToGrpcStatus(answer.status()));
      return;
    }
    const auto& model = active->runtime->model();
    FillCategorization(*answer, model.categories, active->runtime->fusion_weight(), response);
    response->set_dictionary_version(active->info.version());
    response->set_latency_ms(std::chrono::duration<double, std::milli>(
                                 std::chrono::steady_clock::now() - start)
                                 .count());
    reactor->Finish(grpc::Status::OK);
  });
  if (!queued.ok()) {
    reactor->Finish(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                 "roomcatd is at capacity (compute queue full): retry later"));
  }
  return reactor;
}

grpc::ServerReadReactor<v1::SessionRequest>* RoomCategorizerService::UploadSession(
    grpc::CallbackServerContext* ctx, v1::UploadSessionResponse* response) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return new RejectedReadReactor<v1::SessionRequest>(ToGrpcStatus(caller.status()));
  Follower* follower = context_->Following();
  std::function<void()> on_stored;
  if (follower != nullptr) on_stored = [follower] { follower->SessionStored(); };
  return NewUploadReactor(context_->Training(), context_->Options(), response,
                          std::move(*caller), std::move(on_stored));
}

grpc::ServerWriteReactor<v1::RetrainProgress>* RoomCategorizerService::Retrain(
    grpc::CallbackServerContext* ctx, const v1::RetrainRequest* request) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return new RejectedWriteReactor<v1::RetrainProgress>(ToGrpcStatus(caller.status()));
  if (const Status s = caller->MayAdminister("Retrain"); !s.ok()) {
    return new RejectedWriteReactor<v1::RetrainProgress>(ToGrpcStatus(s));
  }
  if (context_->Following() != nullptr) {
    // A follower's versions come from upstream; one trained here would be
    // replaced by the upstream's next activation.
    return new RejectedWriteReactor<v1::RetrainProgress>(grpc::Status(
        grpc::StatusCode::FAILED_PRECONDITION,
        "this roomcatd follows " + context_->UpstreamAddress() +
            ": retrain there (labelled sessions uploaded here are forwarded to it)"));
  }
  return context_->Retraining()->NewReactor(*request);
}

grpc::ServerUnaryReactor* RoomCategorizerService::ListDictionaries(
    grpc::CallbackServerContext* ctx, const v1::ListDictionariesRequest*,
    v1::ListDictionariesResponse* response) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return FinishUnary(ctx, ToGrpcStatus(caller.status()));
  auto list = context_->Registry()->store()->List();
  if (!list.ok()) return FinishUnary(ctx, ToGrpcStatus(list.status()));
  for (auto& info : *list) {
    if (info.active()) response->set_active_version(info.version());
    *response->add_dictionaries() = std::move(info);
  }
  return FinishUnary(ctx, grpc::Status::OK);
}

grpc::ServerUnaryReactor* RoomCategorizerService::GetDictionary(
    grpc::CallbackServerContext* ctx, const v1::GetDictionaryRequest* request,
    v1::DictionaryInfo* response) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return FinishUnary(ctx, ToGrpcStatus(caller.status()));
  std::string version = request->version();
  if (version.empty()) version = context_->ActiveDictionaryVersion();
  if (version.empty()) {
    return FinishUnary(ctx, grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                                         "no version given and no dictionary is active"));
  }
  auto info = context_->Registry()->store()->GetInfo(version);
  if (!info.ok()) return FinishUnary(ctx, ToGrpcStatus(info.status()));
  auto parameters = context_->Registry()->Parameters(version);
  if (!parameters.ok()) return FinishUnary(ctx, ToGrpcStatus(parameters.status()));
  v1::DictionaryParameters* p = info->mutable_parameters();
  *p = std::move(*parameters);
  if (auto active = context_->Registry()->Active(); active && active->info.version() == version) {
    p->set_served(active->runtime->Describe());
  }
  *response = std::move(*info);
  return FinishUnary(ctx, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::DictionaryChunk>* RoomCategorizerService::ExportDictionary(
    grpc::CallbackServerContext* ctx, const v1::ExportDictionaryRequest* request) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return new RejectedWriteReactor<v1::DictionaryChunk>(ToGrpcStatus(caller.status()));
  if (const Status s = caller->MayExport(); !s.ok()) {
    return new RejectedWriteReactor<v1::DictionaryChunk>(ToGrpcStatus(s));
  }
  return NewExportReactor(context_->Registry(), *request, context_->Options().export_chunk_bytes());
}

grpc::ServerReadReactor<v1::DictionaryChunk>* RoomCategorizerService::ImportDictionary(
    grpc::CallbackServerContext* ctx, v1::DictionaryInfo* response) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return new RejectedReadReactor<v1::DictionaryChunk>(ToGrpcStatus(caller.status()));
  if (const Status s = caller->MayAdminister("ImportDictionary"); !s.ok()) {
    return new RejectedReadReactor<v1::DictionaryChunk>(ToGrpcStatus(s));
  }
  return NewImportReactor(context_->Registry(), response,
                          context_->Options().max_dictionary_bytes());
}

grpc::ServerUnaryReactor* RoomCategorizerService::ActivateDictionary(
    grpc::CallbackServerContext* ctx, const v1::ActivateDictionaryRequest* request,
    v1::DictionaryInfo* response) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return FinishUnary(ctx, ToGrpcStatus(caller.status()));
  if (const Status s = caller->MayAdminister("ActivateDictionary"); !s.ok()) {
    return FinishUnary(ctx, ToGrpcStatus(s));
  }
  if (request->version().empty()) {
    return FinishUnary(ctx, grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                                         "ActivateDictionary needs a version"));
  }
  auto info = context_->Registry()->Activate(request->version());
  if (!info.ok()) return FinishUnary(ctx, ToGrpcStatus(info.status()));
  *response = std::move(*info);
  return FinishUnary(ctx, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::DictionaryEvent>* RoomCategorizerService::WatchDictionaries(
    grpc::CallbackServerContext* ctx, const v1::WatchDictionariesRequest* request) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return new RejectedWriteReactor<v1::DictionaryEvent>(ToGrpcStatus(caller.status()));
  return NewWatchReactor(context_->Registry(), ctx, *request);
}

grpc::ServerUnaryReactor* RoomCategorizerService::GetServerInfo(
    grpc::CallbackServerContext* ctx, const v1::GetServerInfoRequest*,
    v1::ServerInfo* response) {
  auto caller = context_->Auth()->Authenticate(*ctx);
  if (!caller.ok()) return FinishUnary(ctx, ToGrpcStatus(caller.status()));
  response->set_version(std::string(kRoomcatVersion));
  response->set_active_dictionary(context_->ActiveDictionaryVersion());
  response->set_compute_threads(context_->ComputeThreads());
  response->set_upstream_address(context_->UpstreamAddress());
  if (const Follower* follower = context_->Following()) {
    const FollowerStats stats = follower->Stats();
    v1::UpstreamStatus* u = response->mutable_upstream();
    u->set_connected(stats.connected);
    u->set_behind(stats.behind);
    u->set_upstream_active_sha256(stats.upstream_active_sha256);
    u->set_contact_age_s(stats.contact_age_s);
    u->set_last_error(stats.last_error);
  }
  for (const RpcAvailability& r : RpcTable()) {
    (r.live ? response->add_live_rpcs() : response->add_unimplemented_rpcs())->assign(r.name);
  }
  return FinishUnary(ctx, grpc::Status::OK);
}

}  // namespace roomcat::server
