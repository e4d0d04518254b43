#include "client/roomcat_client.h"

#include <algorithm>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include "core/common/logging.h"
#include "storage/sha256.h"

namespace roomcat::client {

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

std::string ServingStatusName(HealthCheckResponse::ServingStatus s) {
  return HealthCheckResponse::ServingStatus_Name(s);
}

Result<std::unique_ptr<RoomcatClient>> RoomcatClient::Connect(const ClientOptions& options) {
  if (options.address.empty() || options.address.find(':') == std::string::npos) {
    return InvalidArgumentError("--server must be host:port, got '" + options.address + "'");
  }
  if (!(options.deadline_s > 0)) {
    return InvalidArgumentError("--deadline must be > 0 seconds");
  }
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (options.tls_ca_path.empty()) {
    creds = grpc::InsecureChannelCredentials();
  } else {
    std::ifstream in(options.tls_ca_path, std::ios::binary);
    if (!in) return NotFoundError("cannot read TLS CA file " + options.tls_ca_path);
    std::ostringstream ca;
    ca << in.rdbuf();
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ca.str();
    creds = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);  // the server bounds what it sends
  // A name resolving to several replicas (dns:///roomcat:50051, the headless
  // Service of deploy/k8s) spreads calls over all of them (SPEC §12).
  args.SetLoadBalancingPolicyName("round_robin");
  if (options.initial_reconnect_backoff_ms > 0) {
    args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, options.initial_reconnect_backoff_ms);
    args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, options.initial_reconnect_backoff_ms);
  }
  if (options.max_reconnect_backoff_ms > 0) {
    args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, options.max_reconnect_backoff_ms);
  }
  auto channel = grpc::CreateCustomChannel(options.address, creds, args);
  return std::make_unique<RoomcatClient>(std::move(channel), options);
}

RoomcatClient::RoomcatClient(std::shared_ptr<grpc::Channel> channel, ClientOptions options)
    : options_(std::move(options)),
      channel_(std::move(channel)),
      stub_(v1::RoomCategorizer::NewStub(channel_)),
      health_(grpc::health::v1::Health::NewStub(channel_)) {}

void RoomcatClient::ContextDone::operator()(grpc::ClientContext* ctx) const {
  {
    std::lock_guard<std::mutex> lock(live->mutex);
    live->contexts.erase(ctx);
  }
  delete ctx;
}

RoomcatClient::Context RoomcatClient::NewContext(bool long_call) const {
  Context ctx(new grpc::ClientContext, ContextDone{live_.get()});
  const double deadline_s = long_call && options_.long_call_deadline_s >= 0
                                ? options_.long_call_deadline_s
                                : options_.deadline_s;
  if (deadline_s > 0) {  // 0: no deadline (a long call the caller may cancel)
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::milliseconds(static_cast<int64_t>(deadline_s * 1000)));
  }
  if (!options_.token.empty()) ctx->AddMetadata("authorization", "Bearer " + options_.token);
  std::lock_guard<std::mutex> lock(live_->mutex);
  live_->contexts.insert(ctx.get());
  // A context cancelled before its call starts cancels the call as it starts.
  if (live_->cancelled) ctx->TryCancel();
  return ctx;
}

void RoomcatClient::CancelAll() {
  std::lock_guard<std::mutex> lock(live_->mutex);
  live_->cancelled = true;
  for (grpc::ClientContext* ctx : live_->contexts) ctx->TryCancel();
}

Status RoomcatClient::CallError(const grpc::Status& s, const char* rpc) const {
  const auto code = static_cast<StatusCode>(s.error_code());
  if (code == StatusCode::kUnavailable ||
      (code == StatusCode::kDeadlineExceeded &&
       channel_->GetState(false) != GRPC_CHANNEL_READY)) {
    // Never connected within the deadline: the server is unreachable, which
    // is UNAVAILABLE whatever timer noticed it first.
    return Status(StatusCode::kUnavailable, "cannot reach roomcatd at " + options_.address +
                                                " (" + rpc + ": " + s.error_message() + ")");
  }
  if (code == StatusCode::kDeadlineExceeded) {
    return Status(code, std::string(rpc) + ": the call's deadline passed while roomcatd at " +
                            options_.address + " was still working (" + s.error_message() +
                            "): allow more with --deadline SECONDS");
  }
  return Status(code, std::string(rpc) + ": " + s.error_message());
}

Result<HealthReport> RoomcatClient::Health() {
  HealthReport report{};
  for (auto [service, out] : {std::pair{"", &report.server},
                              std::pair{"roomcat.v1.RoomCategorizer", &report.categorizer}}) {
    HealthCheckRequest request;
    request.set_service(service);
    HealthCheckResponse response;
    auto ctx = NewContext();
    const grpc::Status s = health_->Check(ctx.get(), request, &response);
    if (s.error_code() == grpc::StatusCode::NOT_FOUND) {
      *out = HealthCheckResponse::SERVICE_UNKNOWN;
      continue;
    }
    if (!s.ok()) return CallError(s, "health check");
    *out = response.status();
  }
  auto info = GetServerInfo();
  if (info.ok()) {
    report.info = std::move(*info);
  } else if (info.status().code() == StatusCode::kUnauthenticated ||
             info.status().code() == StatusCode::kPermissionDenied) {
    report.info_error = info.status().message();
  } else {
    return info.status();
  }
  return report;
}

Result<v1::ServerInfo> RoomcatClient::GetServerInfo() {
  v1::ServerInfo info;
  auto ctx = NewContext();
  const grpc::Status s = stub_->GetServerInfo(ctx.get(), v1::GetServerInfoRequest(), &info);
  if (!s.ok()) return CallError(s, "GetServerInfo");
  return info;
}

Result<v1::ListDictionariesResponse> RoomcatClient::ListDictionaries() {
  v1::ListDictionariesResponse response;
  auto ctx = NewContext();
  const grpc::Status s = stub_->ListDictionaries(ctx.get(), {}, &response);
  if (!s.ok()) return CallError(s, "ListDictionaries");
  return response;
}

Result<v1::DictionaryInfo> RoomcatClient::GetDictionary(const std::string& version) {
  v1::GetDictionaryRequest request;
  request.set_version(version);
  v1::DictionaryInfo info;
  auto ctx = NewContext();
  const grpc::Status s = stub_->GetDictionary(ctx.get(), request, &info);
  if (!s.ok()) return CallError(s, "GetDictionary");
  return info;
}

Result<std::pair<v1::DictionaryInfo, std::string>> RoomcatClient::ExportDictionary(
    const std::string& version, uint32_t chunk_bytes) {
  v1::ExportDictionaryRequest request;
  request.set_version(version);
  request.set_chunk_bytes(chunk_bytes);
  auto ctx = NewContext(/*long_call=*/true);
  auto reader = stub_->ExportDictionary(ctx.get(), request);
  v1::DictionaryChunk chunk;
  v1::DictionaryInfo info;
  std::string bytes;
  bool first = true, last = false;
  while (reader->Read(&chunk)) {
    if (first) info = chunk.info();
    first = false;
    if (chunk.offset() != bytes.size()) {
      ctx->TryCancel();
      reader->Finish();
      return DataLossError("export chunk at offset " + std::to_string(chunk.offset()) +
                           ", expected " + std::to_string(bytes.size()));
    }
    bytes += chunk.data();
    last = chunk.last();
  }
  const grpc::Status s = reader->Finish();
  if (!s.ok()) return CallError(s, "ExportDictionary");
  if (!last) return DataLossError("export ended before its last chunk");
  if (storage::Sha256Hex(bytes) != info.content_sha256()) {
    return DataLossError("exported dictionary does not match its sha256 " +
                         info.content_sha256());
  }
  return std::make_pair(std::move(info), std::move(bytes));
}

Result<v1::DictionaryInfo> RoomcatClient::ImportDictionary(const std::string& bytes,
                                                           const v1::DictionaryInfo& announced,
                                                           uint32_t chunk_bytes) {
  if (chunk_bytes == 0) return InvalidArgumentError("chunk_bytes must be > 0");
  auto ctx = NewContext(/*long_call=*/true);
  v1::DictionaryInfo response;
  auto writer = stub_->ImportDictionary(ctx.get(), &response);
  std::size_t offset = 0;
  do {
    v1::DictionaryChunk chunk;
    if (offset == 0) {
      *chunk.mutable_info() = announced;
      if (announced.content_sha256().empty()) {
        chunk.mutable_info()->set_content_sha256(storage::Sha256Hex(bytes));
      }
    }
    const std::size_t n = std::min<std::size_t>(chunk_bytes, bytes.size() - offset);
    chunk.set_offset(offset);
    chunk.set_data(bytes.substr(offset, n));
    offset += n;
    chunk.set_last(offset >= bytes.size());
    if (!writer->Write(chunk)) break;  // the server ended the call; Finish says why
  } while (offset < bytes.size());
  writer->WritesDone();
  const grpc::Status s = writer->Finish();
  if (!s.ok()) return CallError(s, "ImportDictionary");
  return response;
}

Result<v1::DictionaryInfo> RoomcatClient::ActivateDictionary(const std::string& version) {
  v1::ActivateDictionaryRequest request;
  request.set_version(version);
  v1::DictionaryInfo info;
  auto ctx = NewContext();
  const grpc::Status s = stub_->ActivateDictionary(ctx.get(), request, &info);
  if (!s.ok()) return CallError(s, "ActivateDictionary");
  return info;
}

Status RoomcatClient::WatchDictionaries(
    bool send_current, const std::function<bool(const v1::DictionaryEvent&)>& on_event,
    grpc::ClientContext* ctx) {
  grpc::ClientContext own;
  if (ctx == nullptr) ctx = &own;
  if (!options_.token.empty()) ctx->AddMetadata("authorization", "Bearer " + options_.token);
  v1::WatchDictionariesRequest request;
  request.set_send_current(send_current);
  auto reader = stub_->WatchDictionaries(ctx, request);
  v1::DictionaryEvent event;
  while (reader->Read(&event)) {
    if (!on_event(event)) {
      ctx->TryCancel();
      break;
    }
  }
  const grpc::Status s = reader->Finish();
  if (!s.ok() && s.error_code() != grpc::StatusCode::CANCELLED) {
    return CallError(s, "WatchDictionaries");
  }
  return Status::Ok();
}

namespace {

double StampOf(const v1::Header& h) { return h.stamp().sec() + 1e-9 * h.stamp().nanosec(); }

// Scans and odometry merged by stamp (odometry first at a tie), with their
// stamps.
void SensorMessages(const v1::RecordedSession& session, std::vector<v1::SessionRequest>* out,
                    std::vector<double>* stamps) {
  int s = 0, o = 0;
  while (s < session.scans_size() || o < session.odometry_size()) {
    const bool take_odom =
        o < session.odometry_size() &&
        (s >= session.scans_size() ||
         StampOf(session.odometry(o).header()) <= StampOf(session.scans(s).header()));
    v1::SessionRequest r;
    if (take_odom) {
      stamps->push_back(StampOf(session.odometry(o).header()));
      *r.mutable_odometry() = session.odometry(o++);
    } else {
      stamps->push_back(StampOf(session.scans(s).header()));
      *r.mutable_scan() = session.scans(s++);
    }
    out->push_back(std::move(r));
  }
}

// An image's chunks: metadata and size on the first.
void ImageChunks(v1::Image meta, const std::string& image_id, uint32_t image_chunk_bytes,
                 std::vector<v1::SessionRequest>* out) {
  std::string bytes =
      meta.has_raw() ? std::move(*meta.mutable_raw()->mutable_data())
                     : std::move(*meta.mutable_encoded()->mutable_data());
  if (meta.has_raw()) meta.mutable_raw()->clear_data(); else meta.mutable_encoded()->clear_data();
  std::size_t offset = 0;
  do {
    v1::SessionRequest r;
    auto* c = r.mutable_image_chunk();
    c->set_image_id(image_id);
    c->set_offset(offset);
    if (offset == 0) {
      *c->mutable_metadata() = meta;
      c->set_total_bytes(bytes.size());
    }
    const std::size_t n = std::min<std::size_t>(image_chunk_bytes, bytes.size() - offset);
    c->set_data(bytes.substr(offset, n));
    offset += n;
    c->set_last(offset >= bytes.size());
    out->push_back(std::move(r));
  } while (offset < bytes.size());
}

// Image i's chunks.
void ImageMessages(const v1::RecordedSession& session, int i, uint32_t image_chunk_bytes,
                   std::vector<v1::SessionRequest>* out) {
  ImageChunks(session.images(i), "img" + std::to_string(i), image_chunk_bytes, out);
}

v1::SessionRequest StartMessage(const v1::RecordedSession& session) {
  v1::SessionRequest start;
  *start.mutable_start() = session.start();
  return start;
}

v1::SessionRequest EndMessage() {
  v1::SessionRequest end;
  end.mutable_end();
  return end;
}

// A recorded session as stream messages: start, scans and odometry merged by
// stamp, images in chunks, end.
std::vector<v1::SessionRequest> SessionMessages(const v1::RecordedSession& session,
                                                uint32_t image_chunk_bytes) {
  std::vector<v1::SessionRequest> out;
  out.push_back(StartMessage(session));
  std::vector<double> stamps;
  SensorMessages(session, &out, &stamps);
  for (int i = 0; i < session.images_size(); ++i) {
    ImageMessages(session, i, image_chunk_bytes, &out);
  }
  out.push_back(EndMessage());
  return out;
}

}  // namespace

SessionSchedule BurstSchedule(const v1::RecordedSession& session, uint32_t image_chunk_bytes) {
  SessionSchedule s;
  s.messages = SessionMessages(session, image_chunk_bytes);
  s.due_s.assign(s.messages.size(), 0.0);
  return s;
}

SessionSchedule RealtimeSchedule(const v1::RecordedSession& session, double image_every_s,
                                 uint32_t image_chunk_bytes) {
  SessionSchedule out;
  out.messages.push_back(StartMessage(session));
  out.due_s.push_back(0.0);
  std::vector<v1::SessionRequest> sensor;
  std::vector<double> stamps;
  SensorMessages(session, &sensor, &stamps);
  const double t0 = stamps.empty() ? 0.0 : stamps.front();
  double last = 0.0;
  std::size_t k = 0;
  for (int i = 0; i <= session.images_size(); ++i) {
    // The sensor messages due before image i (all of them after the last).
    const double image_due =
        i < session.images_size() ? i * image_every_s : std::numeric_limits<double>::infinity();
    for (; k < sensor.size() && stamps[k] - t0 <= image_due; ++k) {
      last = std::max(last, stamps[k] - t0);
      out.messages.push_back(std::move(sensor[k]));
      out.due_s.push_back(last);
    }
    if (i == session.images_size()) break;
    ImageMessages(session, i, image_chunk_bytes, &out.messages);
    last = std::max(last, image_due);
    out.due_s.resize(out.messages.size(), last);
  }
  out.messages.push_back(EndMessage());
  out.due_s.push_back(last);
  return out;
}

Result<v1::Categorization> RoomcatClient::StreamSession(
    const v1::RecordedSession& session,
    const std::function<void(const v1::SessionUpdate&)>& on_update,
    const std::function<void(int, int)>& on_sent, uint32_t image_chunk_bytes) {
  if (image_chunk_bytes == 0) return InvalidArgumentError("image_chunk_bytes must be > 0");
  const std::vector<v1::SessionRequest> out = SessionMessages(session, image_chunk_bytes);
  const int attempts = std::max(1, options_.session_attempts);
  for (int attempt = 1;; ++attempt) {
    Result<v1::Categorization> r = StreamSessionOnce(out, on_update, on_sent);
    if (r.ok() || r.status().code() != StatusCode::kUnavailable || attempt >= attempts ||
        live_->Cancelled()) {
      return r;
    }
    Logger("client")->warn("session failed ({}); retrying, attempt {} of {}",
                           r.status().ToString(), attempt + 1, attempts);
    // Give the channel a moment to mark the lost server down, so the retry
    // is routed to one that is up.
    std::this_thread::sleep_for(std::chrono::milliseconds(250 * attempt));
  }
}

Result<v1::Categorization> RoomcatClient::StreamSessionOnce(
    const std::vector<v1::SessionRequest>& out,
    const std::function<void(const v1::SessionUpdate&)>& on_update,
    const std::function<void(int, int)>& on_sent) {
  auto ctx = NewContext(/*long_call=*/true);
  auto stream = stub_->Session(ctx.get());
  std::optional<v1::Categorization> final_answer;
  std::thread reader([&] {
    v1::SessionUpdate u;
    while (stream->Read(&u)) {
      if (on_update) on_update(u);
      if (u.has_final()) final_answer = u.final();
    }
  });
  const int total = static_cast<int>(out.size());
  for (int i = 0; i < total; ++i) {
    if (!stream->Write(out[i])) break;  // the server ended the call; Finish says why
    if (on_sent && (i % 50 == 0 || i + 1 == total)) on_sent(i + 1, total);
  }
  stream->WritesDone();
  reader.join();
  const grpc::Status st = stream->Finish();
  if (!st.ok()) return CallError(st, "Session");
  if (!final_answer) return InternalError("the session ended without a final answer");
  return *final_answer;
}

Result<ScheduledAnswer> RoomcatClient::StreamScheduled(
    const SessionSchedule& schedule,
    const std::function<void(const v1::SessionUpdate&)>& on_update) {
  using Clock = std::chrono::steady_clock;
  if (schedule.messages.size() != schedule.due_s.size()) {
    return InvalidArgumentError("schedule: one due time per message");
  }
  auto ctx = NewContext(/*long_call=*/true);
  auto stream = stub_->Session(ctx.get());
  ScheduledAnswer result;
  std::optional<v1::Categorization> final_answer;
  Clock::time_point final_at{};
  std::thread reader([&] {
    v1::SessionUpdate u;
    while (stream->Read(&u)) {
      if (u.has_final()) {
        final_at = Clock::now();
        final_answer = u.final();
      } else if (u.has_progress()) {
        ++result.progress_updates;
      }
      if (on_update) on_update(u);
    }
  });
  const auto t0 = Clock::now();
  Clock::time_point end_at{};
  for (std::size_t i = 0; i < schedule.messages.size(); ++i) {
    const auto due = t0 + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(schedule.due_s[i]));
    std::this_thread::sleep_until(due);
    const auto now = Clock::now();
    result.max_send_lag_s =
        std::max(result.max_send_lag_s, std::chrono::duration<double>(now - due).count());
    if (schedule.messages[i].has_end()) end_at = now;
    if (!stream->Write(schedule.messages[i])) break;  // the server ended the call
  }
  stream->WritesDone();
  reader.join();
  const grpc::Status st = stream->Finish();
  if (!st.ok()) return CallError(st, "Session");
  if (!final_answer) return InternalError("the session ended without a final answer");
  result.final = std::move(*final_answer);
  result.end_sent_s = std::chrono::duration<double>(end_at - t0).count();
  result.end_to_answer_s = std::chrono::duration<double>(final_at - end_at).count();
  return result;
}

struct SessionWriter::Impl {
  const RoomcatClient* client = nullptr;
  RoomcatClient::Context ctx;
  std::unique_ptr<grpc::ClientReaderWriter<v1::SessionRequest, v1::SessionUpdate>> stream;
  std::function<void(const v1::SessionUpdate&)> on_update;
  std::optional<v1::Categorization> final_answer;  // written by reader, read after its join
  std::thread reader;
  bool writes_done = false;
  bool finished = false;

  void Read() {
    v1::SessionUpdate u;
    while (stream->Read(&u)) {
      if (on_update) on_update(u);
      if (u.has_final()) final_answer = u.final();
    }
  }
};

SessionWriter::SessionWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

SessionWriter::~SessionWriter() {
  if (!impl_->finished) {
    impl_->ctx->TryCancel();
    if (impl_->reader.joinable()) impl_->reader.join();
    impl_->stream->Finish();
  }
}

bool SessionWriter::Write(const v1::SessionRequest& message) {
  if (impl_->writes_done) return false;
  return impl_->stream->Write(message);
}

bool SessionWriter::WriteImage(const std::string& image_id, const v1::Image& image,
                               uint32_t image_chunk_bytes) {
  if (image_chunk_bytes == 0) return false;
  std::vector<v1::SessionRequest> chunks;
  ImageChunks(image, image_id, image_chunk_bytes, &chunks);
  for (const auto& c : chunks) {
    if (!Write(c)) return false;
  }
  return true;
}

void SessionWriter::Cancel() { impl_->ctx->TryCancel(); }

Result<v1::Categorization> SessionWriter::Finish() {
  if (impl_->finished) return FailedPreconditionError("the session was already finished");
  if (!impl_->writes_done) {
    impl_->stream->Write(EndMessage());  // a refusal shows in the status below
    impl_->stream->WritesDone();
    impl_->writes_done = true;
  }
  impl_->reader.join();
  const grpc::Status st = impl_->stream->Finish();
  impl_->finished = true;
  if (!st.ok()) return impl_->client->CallError(st, "Session");
  if (!impl_->final_answer) return InternalError("the session ended without a final answer");
  return *impl_->final_answer;
}

Result<std::unique_ptr<SessionWriter>> RoomcatClient::OpenSession(
    const v1::SessionStart& start, std::function<void(const v1::SessionUpdate&)> on_update) {
  auto impl = std::make_unique<SessionWriter::Impl>();
  impl->client = this;
  impl->ctx = NewContext(/*long_call=*/true);
  impl->on_update = std::move(on_update);
  impl->stream = stub_->Session(impl->ctx.get());
  SessionWriter::Impl* raw = impl.get();
  impl->reader = std::thread([raw] { raw->Read(); });
  std::unique_ptr<SessionWriter> writer(new SessionWriter(std::move(impl)));
  v1::SessionRequest r;
  *r.mutable_start() = start;
  if (!writer->Write(r)) {
    // The stream ended before `start` went out: Finish says why.
    auto answer = writer->Finish();
    return answer.ok() ? InternalError("the session ended at its start") : answer.status();
  }
  return writer;
}

Result<v1::UploadSessionResponse> RoomcatClient::UploadSession(
    const v1::RecordedSession& session, uint32_t image_chunk_bytes) {
  if (image_chunk_bytes == 0) return InvalidArgumentError("image_chunk_bytes must be > 0");
  auto ctx = NewContext(/*long_call=*/true);
  v1::UploadSessionResponse response;
  auto writer = stub_->UploadSession(ctx.get(), &response);
  for (const auto& m : SessionMessages(session, image_chunk_bytes)) {
    if (!writer->Write(m)) break;  // the server ended the call; Finish says why
  }
  writer->WritesDone();
  const grpc::Status s = writer->Finish();
  if (!s.ok()) return CallError(s, "UploadSession");
  return response;
}

Result<v1::RetrainProgress> RoomcatClient::Retrain(
    const v1::RetrainRequest& request,
    const std::function<void(const v1::RetrainProgress&)>& on_progress) {
  auto ctx = NewContext(/*long_call=*/true);
  auto reader = stub_->Retrain(ctx.get(), request);
  v1::RetrainProgress p, last;
  while (reader->Read(&p)) {
    if (on_progress) on_progress(p);
    last = p;
  }
  const grpc::Status s = reader->Finish();
  if (!s.ok()) return CallError(s, "Retrain");
  return last;
}

Result<v1::Categorization> RoomcatClient::Categorize(const v1::RecordedSession& session) {
  v1::CategorizeRequest request;
  *request.mutable_session() = session;
  v1::Categorization answer;
  auto ctx = NewContext(/*long_call=*/true);
  const grpc::Status s = stub_->Categorize(ctx.get(), request, &answer);
  if (!s.ok()) return CallError(s, "Categorize");
  return answer;
}

}  // namespace roomcat::client
