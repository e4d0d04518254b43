#ifndef ROOMCAT_SERVER_SERVICE_IMPL_H_
#define ROOMCAT_SERVER_SERVICE_IMPL_H_

// The RoomCategorizer service (callback API): one small reactor per
// streaming RPC. Handlers touch shared server state only through
// ServiceContext; network threads never compute.

#include <atomic>
#include <string>
#include <vector>

#include "core/common/thread_pool.h"
#include "roomcat/v1/options.pb.h"
#include "roomcat/v1/service.grpc.pb.h"
#include "server/admission.h"
#include "server/fair_queue.h"
#include "server/auth.h"
#include "server/dictionary_registry.h"
#include "server/follower.h"
#include "server/training_handlers.h"

namespace roomcat::server {

// What handlers may see of the server.
class ServiceContext {
 public:
  virtual ~ServiceContext() = default;
  virtual std::string ActiveDictionaryVersion() const = 0;
  virtual int ComputeThreads() const = 0;
  virtual std::string UpstreamAddress() const = 0;
  virtual DictionaryRegistry* Registry() const = 0;
  virtual const v1::ServerOptions& Options() const = 0;
  virtual ThreadPool* Compute() const = 0;
  virtual storage::TrainingStore* Training() const = 0;
  virtual Retrainer* Retraining() const = 0;
  virtual const Authenticator* Auth() const = 0;
  // Open Session streams (the session handler counts them in and out).
  virtual std::atomic<int>* ActiveSessions() const = 0;
  // Sessions admitted by the compute they will need (server/admission.h).
  virtual SessionAdmission* Admission() const = 0;
  // Sessions' compute tasks, shared fairly across robots (server/fair_queue.h).
  virtual FairQueue* Fair() const = 0;
  // Follow mode only (else null): told when a labelled session was stored.
  virtual Follower* Following() const = 0;
};

// RPC names and whether this build serves them; the README's table of live
// RPCs is checked against this list by a test.
struct RpcAvailability {
  std::string name;
  bool live;
  std::string capability;  // what it does; for unimplemented ones, which issue brings it
};
const std::vector<RpcAvailability>& RpcTable();

class RoomCategorizerService final : public v1::RoomCategorizer::CallbackService {
 public:
  explicit RoomCategorizerService(const ServiceContext* context) : context_(context) {}

  grpc::ServerBidiReactor<v1::SessionRequest, v1::SessionUpdate>* Session(
      grpc::CallbackServerContext* ctx) override;
  grpc::ServerUnaryReactor* Categorize(grpc::CallbackServerContext* ctx,
                                       const v1::CategorizeRequest* request,
                                       v1::Categorization* response) override;
  grpc::ServerReadReactor<v1::SessionRequest>* UploadSession(
      grpc::CallbackServerContext* ctx, v1::UploadSessionResponse* response) override;
  grpc::ServerWriteReactor<v1::RetrainProgress>* Retrain(
      grpc::CallbackServerContext* ctx, const v1::RetrainRequest* request) override;
  grpc::ServerUnaryReactor* ListDictionaries(grpc::CallbackServerContext* ctx,
                                             const v1::ListDictionariesRequest* request,
                                             v1::ListDictionariesResponse* response) override;
  grpc::ServerUnaryReactor* GetDictionary(grpc::CallbackServerContext* ctx,
                                          const v1::GetDictionaryRequest* request,
                                          v1::DictionaryInfo* response) override;
  grpc::ServerWriteReactor<v1::DictionaryChunk>* ExportDictionary(
      grpc::CallbackServerContext* ctx, const v1::ExportDictionaryRequest* request) override;
  grpc::ServerReadReactor<v1::DictionaryChunk>* ImportDictionary(
      grpc::CallbackServerContext* ctx, v1::DictionaryInfo* response) override;
  grpc::ServerUnaryReactor* ActivateDictionary(grpc::CallbackServerContext* ctx,
                                               const v1::ActivateDictionaryRequest* request,
                                               v1::DictionaryInfo* response) override;
  grpc::ServerWriteReactor<v1::DictionaryEvent>* WatchDictionaries(
      grpc::CallbackServerContext* ctx, const v1::WatchDictionariesRequest* request) override;
  grpc::ServerUnaryReactor* GetServerInfo(grpc::CallbackServerContext* ctx,
                                          const v1::GetServerInfoRequest* request,
                                          v1::ServerInfo* response) override;

 private:
  const ServiceContext* context_;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_SERVICE_IMPL_H_
