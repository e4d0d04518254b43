#include "server/follower.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <random>

#include "core/common/clock.h"
#include "core/common/logging.h"
#include "roomcat/v1/session.pb.h"

namespace roomcat::server {
namespace {

// Sessions forwarded per round (each is one UploadSession call).
constexpr int kForwardBatch = 16;

int Ms(double seconds) { return static_cast<int>(std::lround(seconds * 1000)); }

// The channel to the upstream: RoomcatClient::Connect's, plus keepalive and
// a reconnection backoff bounded by upstream.keepalive_s (the class comment
// says why). One upstream, so gRPC's default pick_first: a name resolving to
// several addresses must not spread a follower over different stores.
Result<std::shared_ptr<grpc::Channel>> UpstreamChannel(const v1::ServerOptions& options) {
  const std::string& address = options.upstream_address();
  if (address.find(':') == std::string::npos) {
    return InvalidArgumentError("upstream_address must be host:port, got '" + address + "'");
  }
  const v1::UpstreamOptions& u = options.upstream();
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!u.tls_ca_path().empty()) {
    std::ifstream in(u.tls_ca_path(), std::ios::binary);
    if (!in) return NotFoundError("cannot read upstream.tls_ca_path " + u.tls_ca_path());
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    credentials = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);  // the upstream bounds what it sends
  const double initial = u.initial_backoff_s();
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, Ms(initial));
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, Ms(initial));
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS,
              Ms(std::max(initial, std::min(u.max_backoff_s(), u.keepalive_s()))));
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, Ms(u.keepalive_s()));
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, Ms(u.keepalive_timeout_s()));
  // Ping with no call in flight too (between a lost watch and the next one),
  // and without limit on a stream that sends no data (gRPC stops after 2).
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  args.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  return grpc::CreateCustomChannel(address, credentials, args);
}

}  // namespace

Follower::Follower(const v1::ServerOptions& options, DictionaryRegistry* registry,
                   storage::TrainingStore* training)
    : options_(options),
      origin_("upstream:" + options.upstream_address()),
      registry_(registry),
      training_(training),
      lost_at_(std::chrono::steady_clock::now()) {}

Follower::~Follower() { Shutdown(); }

Status Follower::Start() {
  RC_ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> channel, UpstreamChannel(options_));
  client::ClientOptions c;
  c.address = options_.upstream_address();
  c.deadline_s = options_.default_deadline_s();
  c.token = options_.upstream().token();
  c.tls_ca_path = options_.upstream().tls_ca_path();
  upstream_ = std::make_unique<client::RoomcatClient>(std::move(channel), c);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    lost_at_ = std::chrono::steady_clock::now();
  }
  Logger("server")->info(
      "following upstream {} (dictionaries in, labelled sessions out; keepalive {} s)", c.address,
      options_.upstream().keepalive_s());
  watch_thread_ = std::thread([this] { WatchLoop(); });
  forward_thread_ = std::thread([this] { ForwardLoop(); });
  return Status::Ok();
}

void Follower::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !watch_thread_.joinable() && !forward_thread_.joinable()) return;
    stopping_ = true;
    if (watch_ctx_ != nullptr) watch_ctx_->TryCancel();
  }
  // An export, list or upload in flight to a hung upstream would otherwise
  // hold the join below for up to default_deadline_s.
  if (upstream_) upstream_->CancelAll();
  wake_.notify_all();
  if (watch_thread_.joinable()) watch_thread_.join();
  if (forward_thread_.joinable()) forward_thread_.join();
}

void Follower::SessionStored() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    forward_requested_ = true;
  }
  wake_.notify_all();
}

FollowerStats Follower::Stats() const {
  FollowerStats s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    s = stats_;
    s.contact_age_s =
        s.connected ? 0
                    : std::chrono::duration<double>(std::chrono::steady_clock::now() - lost_at_)
                          .count();
  }
  const auto active = registry_->Active();
  const std::string ours = active ? active->info.content_sha256() : "";
  s.behind = !s.connected ||
             (!s.upstream_active_sha256.empty() && s.upstream_active_sha256 != ours);
  return s;
}

void Follower::Contact(const std::string* active) {
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.connected = true;
  if (active != nullptr) stats_.upstream_active_sha256 = *active;
}

void Follower::Disconnected() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!stats_.connected) return;
  stats_.connected = false;
  lost_at_ = std::chrono::steady_clock::now();
}

bool Follower::SleepFor(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return stopping_; });
  return !stopping_;
}

double Follower::NextBackoff(double* backoff, double cap) const {
  // Full jitter keeps a fleet of replicas from reconnecting in lockstep
  // after the upstream restarts.
  thread_local std::mt19937_64 rng{std::random_device{}()};
  const double wait =
      std::uniform_real_distribution<double>(0.5, 1.0)(rng) * std::min(*backoff, cap);
  *backoff = std::min(*backoff * 2, options_.upstream().max_backoff_s());
  return wait;
}

void Follower::WatchLoop() {
  auto log = Logger("server");
  double backoff = options_.upstream().initial_backoff_s();
  std::string last_failure;  // the previous attempt's
  for (;;) {
    bool connected = false;
    const Status s = FollowOnce(&connected);
    Disconnected();
    const std::string failure = s.ToString();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return;
      stats_.last_error = failure;
    }
    // A connection that worked means the upstream was healthy: start the
    // backoff over; repeated failures to connect grow it.
    if (connected) backoff = options_.upstream().initial_backoff_s();
    // Unreachable (down, restarting, a partition): try again soon whatever
    // the backoff grew to, so the replica catches up within seconds of the
    // upstream's return. A connection attempt costs the upstream nothing.
    const double cap = s.code() == StatusCode::kUnavailable ? options_.upstream().keepalive_s()
                                                            : options_.upstream().max_backoff_s();
    const double wait = NextBackoff(&backoff, cap);
    // An upstream down for an hour fails the same way every keepalive_s:
    // warn when the failure changes, not at every attempt.
    const bool repeated = !connected && failure == last_failure;
    log->log(repeated ? spdlog::level::debug : spdlog::level::warn,
             "upstream {} watch ended ({}); reconnecting in {:.1f} s",
             options_.upstream_address(), failure, wait);
    last_failure = failure;
    if (!SleepFor(wait)) return;
  }
}

Status Follower::FollowOnce(bool* connected) {
  // Catch up on everything the upstream has (versions created while we were
  // away), then follow its events. The watch's CURRENT event names the
  // upstream's active version.
  RC_ASSIGN_OR_RETURN(v1::ListDictionariesResponse list, upstream_->ListDictionaries());
  *connected = true;
  std::string upstream_active;
  for (const v1::DictionaryInfo& info : list.dictionaries()) {
    if (info.active()) upstream_active = info.content_sha256();
  }
  Contact(&upstream_active);
  // Our versions by content, read once per connection and kept current by
  // Sync (only this thread imports into the store on a follower).
  LocalVersions local;
  {
    RC_ASSIGN_OR_RETURN(std::vector<v1::DictionaryInfo> stored, registry_->store()->List());
    for (const auto& l : stored) local[l.content_sha256()] = l.version();
  }
  for (const v1::DictionaryInfo& info : list.dictionaries()) {
    RC_RETURN_IF_ERROR(Sync(info, /*activate=*/false, &local));
  }
  grpc::ClientContext ctx;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return Status::Ok();
    watch_ctx_ = &ctx;
    ++stats_.connections;
  }
  Status failure;
  Status stream = upstream_->WatchDictionaries(
      /*send_current=*/true,
      [&](const v1::DictionaryEvent& e) {
        const bool activate = e.kind() == v1::DictionaryEvent::ACTIVATED ||
                              e.kind() == v1::DictionaryEvent::CURRENT;
        // Known before the import and activation below: behind until they succeed.
        if (activate) Contact(&e.info().content_sha256());
        failure = Sync(e.info(), activate, &local);
        return failure.ok();  // a failed import reconnects and catches up
      },
      &ctx);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    watch_ctx_ = nullptr;
    if (stopping_) return Status::Ok();
  }
  if (!failure.ok()) return failure;
  if (stream.ok()) return UnavailableError("the upstream ended the watch (shutting down?)");
  return stream;
}

Status Follower::Sync(const v1::DictionaryInfo& info, bool activate, LocalVersions* local) {
  if (info.version().empty()) return Status::Ok();
  // Versions are content-addressed across servers: the local version number
  // may differ, the sha256 does not.
  std::string version;
  if (auto it = local->find(info.content_sha256()); it != local->end()) version = it->second;
  if (version.empty()) {
    RC_ASSIGN_OR_RETURN(auto exported, upstream_->ExportDictionary(info.version()));
    storage::PutDictionaryOptions put;
    put.origin = origin_ + " " + info.version();
    RC_ASSIGN_OR_RETURN(v1::DictionaryInfo stored,
                        registry_->PutSerialized(exported.second, info.content_sha256(), put));
    version = stored.version();
    (*local)[info.content_sha256()] = version;
    Logger("server")->info("imported upstream {} as {} ({})", info.version(), version,
                           info.content_sha256().substr(0, 12));
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.imported;
  }
  if (activate && registry_->ActiveVersion() != version) {
    RC_RETURN_IF_ERROR(registry_->Activate(version).status());
    Logger("server")->info("activated {} (upstream {} activated it)", version, info.version());
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.activated;
  }
  return Status::Ok();
}

void Follower::ForwardLoop() {
  auto log = Logger("server");
  const double interval = options_.upstream().forward_interval_s();
  double backoff = options_.upstream().initial_backoff_s();
  for (;;) {
    auto forwarded = ForwardPending();
    double wait = interval;
    if (!forwarded.ok()) {
      wait = NextBackoff(&backoff, options_.upstream().max_backoff_s());
      log->warn("forwarding sessions to {} failed ({}); retrying in {:.1f} s",
                options_.upstream_address(), forwarded.status().ToString(), wait);
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.last_error = forwarded.status().ToString();
    } else {
      backoff = options_.upstream().initial_backoff_s();
      if (*forwarded == kForwardBatch) wait = 0;  // more may be waiting
    }
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, std::chrono::duration<double>(wait),
                   [this] { return stopping_ || forward_requested_; });
    if (stopping_) return;
    forward_requested_ = false;
  }
}

Result<int> Follower::ForwardPending() {
  RC_ASSIGN_OR_RETURN(auto pending, training_->LoadUnforwarded(kForwardBatch));
  int done = 0;
  for (const auto& [robot_id, session_id, bytes] : pending) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) break;
    }
    v1::RecordedSession recorded;
    if (!recorded.ParseFromString(bytes)) {
      return DataLossError("stored training session '" + session_id + "' of robot '" + robot_id +
                           "' is corrupt");
    }
    auto r = upstream_->UploadSession(recorded);
    // Already there (a restart between upload and mark): that is forwarded.
    if (!r.ok() && r.status().code() == StatusCode::kInvalidArgument) {
      // The upstream will never take it (e.g. a category it does not know):
      // retrying would block every session behind it.
      Logger("server")->error("upstream refused training session {} for good: {}", session_id,
                              r.status().ToString());
    } else if (!r.ok() && r.status().code() != StatusCode::kAlreadyExists) {
      return r.status().WithContext("session " + session_id);
    }
    RC_RETURN_IF_ERROR(training_->MarkForwarded(robot_id, session_id, NowUnixMs()));
    ++done;
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.forwarded;
  }
  if (done > 0) {
    Logger("server")->info("forwarded {} training session(s) to {}", done,
                           options_.upstream_address());
  }
  return done;
}

}  // namespace roomcat::server
