#include "server/server.h"

#include <chrono>
#include <fstream>
#include <sstream>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include "core/common/logging.h"
#include "server/config.h"
#include "storage/schema.h"
#include "storage/store_lock.h"

namespace roomcat::server {
namespace {

Result<std::string> ReadFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read " + what + " " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Result<std::shared_ptr<grpc::ServerCredentials>> MakeCredentials(const v1::TlsOptions& tls) {
  if (tls.cert_path().empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions ssl;
  RC_ASSIGN_OR_RETURN(std::string cert, ReadFile(tls.cert_path(), "tls.cert_path"));
  RC_ASSIGN_OR_RETURN(std::string key, ReadFile(tls.key_path(), "tls.key_path"));
  ssl.pem_key_cert_pairs.push_back({std::move(key), std::move(cert)});
  if (!tls.client_ca_path().empty()) {
    RC_ASSIGN_OR_RETURN(ssl.pem_root_certs, ReadFile(tls.client_ca_path(), "tls.client_ca_path"));
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

}  // namespace

RoomcatServer::RoomcatServer(const v1::ServerOptions& options) : options_(options) {}

RoomcatServer::~RoomcatServer() {
  Shutdown();
  Wait();
}

int StartFailureExitCode(const Status& status) {
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
    case StatusCode::kFailedPrecondition:
    case StatusCode::kDataLoss:  // a corrupt store stays corrupt across restarts
      return 2;
    default:
      return 1;
  }
}

Result<std::unique_ptr<RoomcatServer>> RoomcatServer::Start(const v1::ServerOptions& options) {
  auto log = Logger("server");
  std::unique_ptr<RoomcatServer> self(new RoomcatServer(options));

  // Before the database is opened: a second server must not even migrate it.
  RC_ASSIGN_OR_RETURN(self->store_lock_, storage::StoreLock::Acquire(options.database_path()));
  RC_ASSIGN_OR_RETURN(self->db_, storage::OpenRoomcatDatabase(options.database_path()));
  RC_RETURN_IF_ERROR(storage::QuickCheckStore(*self->db_));
  self->dictionaries_ = storage::NewSqliteDictionaryStore(self->db_.get());
  self->training_ = storage::NewSqliteTrainingStore(self->db_.get());

  ThreadPoolOptions pool_options{.num_threads = options.compute_threads(),
                                 .max_queue = options.max_queued_tasks()};
  RC_RETURN_IF_ERROR(pool_options.Validate());
  self->compute_ = std::make_unique<ThreadPool>(pool_options);
  self->admission_ = std::make_unique<SessionAdmission>(self->compute_->num_threads());
  self->fair_ = std::make_unique<FairQueue>(self->compute_.get());
  const categorize::RuntimeOptions runtime = RuntimeOptionsFrom(options);
  RC_RETURN_IF_ERROR(runtime.Validate().WithContext("config"));
  self->registry_ = std::make_unique<DictionaryRegistry>(self->dictionaries_.get(), runtime,
                                                         self->compute_.get());
  const categorize::TrainerOptions trainer = TrainerOptionsFrom(options);
  RC_RETURN_IF_ERROR(trainer.Validate().WithContext("config"));
  self->retrainer_ = std::make_unique<Retrainer>(self->training_.get(), self->registry_.get(),
                                                 trainer, self->compute_.get(),
                                                 options.vision().has_feature_config());
  RC_RETURN_IF_ERROR(self->registry_->LoadActiveFromStore().WithContext(
      "store " + options.database_path()));
  log->info("store {} open (active dictionary: {})", options.database_path(),
            self->registry_->ActiveVersion().empty() ? "none" : self->registry_->ActiveVersion());

  RC_ASSIGN_OR_RETURN(const v1::AuthOptions auth, EffectiveAuthOptions(options.auth()));
  self->auth_ = std::make_unique<Authenticator>(auth);
  if (self->auth_->enabled()) {
    log->info("tokens required ({} robots, {} relays, {} operators)", auth.robot_tokens_size(),
              auth.relay_robots_size(), auth.operator_tokens_size());
  }
  self->service_ = std::make_unique<RoomCategorizerService>(self.get());
  // Made before the server starts: handlers read follower_ (a follower
  // refuses Retrain), so it must not change once calls can arrive. It is
  // started (threads, upstream) only once this server is listening.
  if (!options.upstream_address().empty()) {
    self->follower_ =
        std::make_unique<Follower>(options, self->registry_.get(), self->training_.get());
  }

  RC_ASSIGN_OR_RETURN(auto credentials, MakeCredentials(options.tls()));
  grpc::EnableDefaultHealthCheckService(true);
  if (options.reflection()) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // gRPC sets SO_REUSEPORT by default, which would let a second roomcatd
  // silently share a port with the first.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // Followers ping their upstream (upstream.keepalive_s) on a watch stream
  // that carries no data for hours; gRPC's default takes a ping more often
  // than every 5 minutes, or one without a call, as abuse and ends the
  // connection with GOAWAY.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             static_cast<int>(options.min_ping_interval_s() * 1000));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddListeningPort(options.listen_address(), credentials, &self->port_);
  builder.RegisterService(self->service_.get());
  if (options.reflection()) {
    self->reflection_v1_ = std::make_unique<ReflectionV1Service>(std::vector<std::string>{
        "roomcat.v1.RoomCategorizer", "grpc.health.v1.Health",
        "grpc.reflection.v1.ServerReflection", "grpc.reflection.v1alpha.ServerReflection"});
    builder.RegisterService(self->reflection_v1_.get());
  }
  if (!options.metrics_address().empty()) {
    RoomcatServer* server = self.get();
    MetricSources sources{
        .queue_depth = [server] { return static_cast<double>(server->compute_->queue_depth()); },
        .queue_capacity = [server] { return static_cast<double>(server->compute_->max_queue()); },
        .compute_threads = [server] { return static_cast<double>(server->compute_->num_threads()); },
        .active_sessions = [server] { return static_cast<double>(server->active_sessions_.load()); },
        .dictionary_version = [server] { return server->registry_->ActiveVersion(); },
    };
    if (self->follower_) {
      sources.upstream = [server] {
        const FollowerStats s = server->follower_->Stats();
        return UpstreamGauges{
            .connected = s.connected, .behind = s.behind, .contact_age_s = s.contact_age_s};
      };
    }
    RC_ASSIGN_OR_RETURN(self->metrics_, ServerMetrics::Start(options.metrics_address(), sources));
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> creators;
    creators.push_back(self->metrics_->NewInterceptorFactory());
    builder.experimental().SetInterceptorCreators(std::move(creators));
  }
  builder.SetMaxReceiveMessageSize(static_cast<int>(options.max_message_bytes()));
  builder.SetMaxSendMessageSize(static_cast<int>(options.max_message_bytes()));
  self->server_ = builder.BuildAndStart();
  if (!self->server_ || self->port_ == 0) {
    return UnavailableError("cannot listen on " + options.listen_address() +
                            " (address in use, or not a local address?)");
  }
  auto* health = self->server_->GetHealthCheckService();
  health->SetServingStatus("", true);
  // Readiness follows activation (SERVING once a dictionary is active).
  self->registry_->SetReadinessCallback(
      [health](bool ready) { health->SetServingStatus(kHealthServiceName, ready); });
  log->info("listening on {} ({} compute threads, queue {})", self->address(),
            self->compute_->num_threads(), self->compute_->max_queue());
  if (self->follower_) {
    RC_RETURN_IF_ERROR(self->follower_->Start().WithContext("upstream_address"));
  }
  std::atomic<int>* open_sessions = &self->active_sessions_;
  self->trimmer_ = std::make_unique<IdleMemoryTrimmer>(
      options.idle_memory_trim_s(), [open_sessions] { return open_sessions->load() == 0; });
  return self;
}

std::string RoomcatServer::address() const {
  const std::string& listen = options_.listen_address();
  std::string host = listen.substr(0, listen.rfind(':'));
  if (host.empty() || host == "0.0.0.0" || host == "[::]") host = "127.0.0.1";
  return host + ":" + std::to_string(port_);
}

std::shared_ptr<grpc::Channel> RoomcatServer::InProcessChannel() {
  return server_->InProcessChannel(grpc::ChannelArguments());
}

void RoomcatServer::Shutdown() {
  std::call_once(shutdown_once_, [this] {
    if (!server_) return;
    auto log = Logger("server");
    log->info("shutting down: health NOT_SERVING, draining calls for up to {} s",
              options_.shutdown_grace_s());
    registry_->SetReadinessCallback(nullptr);
    server_->GetHealthCheckService()->SetServingStatus(false);
    registry_->CloseAll();  // watch streams end instead of holding shutdown
    if (follower_) follower_->Shutdown();  // its imports need the registry
    if (trimmer_) trimmer_->Shutdown();
    const auto deadline =
        std::chrono::system_clock::now() +
        std::chrono::milliseconds(static_cast<int64_t>(options_.shutdown_grace_s() * 1000));
    server_->Shutdown(deadline);
    retrainer_->Shutdown();  // a run in progress stops at its next check (before the pool goes)
    compute_->Shutdown();
    log->info("shut down");
  });
}

void RoomcatServer::Wait() {
  if (server_) server_->Wait();
}

std::string RoomcatServer::ActiveDictionaryVersion() const {
  return registry_->ActiveVersion();
}

int RoomcatServer::ComputeThreads() const { return compute_ ? compute_->num_threads() : 0; }

std::string RoomcatServer::UpstreamAddress() const { return options_.upstream_address(); }

}  // namespace roomcat::server
