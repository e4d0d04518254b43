#include "server/metrics.h"

#include <chrono>
#include <exception>

#include <grpcpp/server_context.h>
#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

#include "core/common/logging.h"
#include "core/common/status.h"

namespace roomcat::server {
namespace {

using Clock = std::chrono::steady_clock;

// Sessions run from milliseconds (a refused call) to minutes (a whole tour
// with images); retrains longer.
const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  static const auto* const kBuckets = new prometheus::Histogram::BucketBoundaries{
      0.001, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120, 300};
  return *kBuckets;
}

prometheus::MetricFamily Gauge(std::string name, std::string help, double value,
                               std::vector<prometheus::ClientMetric::Label> labels = {}) {
  prometheus::MetricFamily f;
  f.name = std::move(name);
  f.help = std::move(help);
  f.type = prometheus::MetricType::Gauge;
  prometheus::ClientMetric m;
  m.label = std::move(labels);
  m.gauge.value = value;
  f.metric.push_back(std::move(m));
  return f;
}

// Times one call from its creation (the first byte) to the status it sends.
class MetricsInterceptor : public grpc::experimental::Interceptor {
 public:
  MetricsInterceptor(grpc::experimental::ServerRpcInfo* info, ServerMetrics* metrics)
      : method_(info->method() ? info->method() : "unknown"),
        context_(info->server_context()),
        metrics_(metrics),
        start_(Clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    using grpc::experimental::InterceptionHookPoints;
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      metrics_->ObserveRpc(method_, Outcome(methods->GetSendStatus().error_code()),
                           std::chrono::duration<double>(Clock::now() - start_).count());
    }
    methods->Proceed();
  }

 private:
  // What the caller got. A call whose deadline passed or that its client
  // cancelled ends on the client's side; the status a handler sends after
  // that (often "stream ended early": its reads failed) never reaches
  // anyone, so the call counts as DEADLINE_EXCEEDED or CANCELLED.
  int Outcome(grpc::StatusCode sent) const {
    if (context_ == nullptr || !context_->IsCancelled()) return sent;
    if (sent == grpc::StatusCode::DEADLINE_EXCEEDED) return sent;
    // The client's clock runs out first: its deadline is its send time plus
    // the timeout, ours the arrival time plus the timeout, so its cancel
    // reaches us a transit time before our deadline. A cancel that close to
    // the deadline (kDeadlineSlack) is the deadline's.
    constexpr auto kDeadlineSlack = std::chrono::milliseconds(200);
    return std::chrono::system_clock::now() + kDeadlineSlack >= context_->deadline()
               ? grpc::StatusCode::DEADLINE_EXCEEDED
               : grpc::StatusCode::CANCELLED;
  }

  const std::string method_;
  grpc::ServerContextBase* const context_;
  ServerMetrics* const metrics_;
  const Clock::time_point start_;
};

class MetricsInterceptorFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit MetricsInterceptorFactory(ServerMetrics* metrics) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new MetricsInterceptor(info, metrics_);
  }

 private:
  ServerMetrics* const metrics_;
};

}  // namespace

// The counters and histograms, plus the gauges read from the server at
// scrape time.
class ServerMetrics::Sampler : public prometheus::Collectable {
 public:
  Sampler(std::shared_ptr<prometheus::Registry> registry, MetricSources sources)
      : registry_(std::move(registry)), sources_(std::move(sources)) {}

  std::vector<prometheus::MetricFamily> Collect() const override {
    std::vector<prometheus::MetricFamily> out = registry_->Collect();
    auto value = [](const std::function<double()>& f) { return f ? f() : 0.0; };
    out.push_back(Gauge("roomcat_compute_queue_depth",
                        "Tasks waiting for a compute thread.", value(sources_.queue_depth)));
    out.push_back(Gauge("roomcat_compute_queue_capacity",
                        "Queued tasks beyond which calls get RESOURCE_EXHAUSTED.",
                        value(sources_.queue_capacity)));
    out.push_back(Gauge("roomcat_compute_threads", "Compute pool threads.",
                        value(sources_.compute_threads)));
    out.push_back(Gauge("roomcat_active_sessions", "Open Session streams.",
                        value(sources_.active_sessions)));
    const std::string version = sources_.dictionary_version ? sources_.dictionary_version() : "";
    prometheus::MetricFamily info =
        Gauge("roomcat_dictionary_info", "1 for the active dictionary version (none: no series).",
              1.0, {{"version", version}});
    if (version.empty()) info.metric.clear();
    out.push_back(std::move(info));
    if (sources_.upstream) {
      const UpstreamGauges u = sources_.upstream();
      out.push_back(Gauge("roomcat_follower_upstream_connected",
                          "1 while the watch stream to the upstream is open (keepalive-checked).",
                          u.connected ? 1 : 0));
      out.push_back(Gauge("roomcat_follower_behind",
                          "1 when the upstream cannot be reached or its active dictionary is "
                          "not the one served here.",
                          u.behind ? 1 : 0));
      out.push_back(Gauge("roomcat_follower_upstream_contact_age_seconds",
                          "Seconds since the upstream was last reachable (0 while connected).",
                          u.contact_age_s));
    }
    return out;
  }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  MetricSources sources_;
};

Result<std::unique_ptr<ServerMetrics>> ServerMetrics::Start(const std::string& address,
                                                            MetricSources sources) {
  if (address.find(':') == std::string::npos) {
    return InvalidArgumentError("metrics_address must be host:port, got '" + address + "'");
  }
  std::unique_ptr<ServerMetrics> self(new ServerMetrics());
  self->registry_ = std::make_shared<prometheus::Registry>();
  self->requests_ = &prometheus::BuildCounter()
                         .Name("roomcat_rpc_requests_total")
                         .Help("Finished gRPC calls by method and status code.")
                         .Register(*self->registry_);
  self->durations_ = &prometheus::BuildHistogram()
                          .Name("roomcat_rpc_duration_seconds")
                          .Help("Wall time of finished gRPC calls, first byte to status.")
                          .Register(*self->registry_);
  self->sampler_ = std::make_shared<Sampler>(self->registry_, std::move(sources));
  try {
    // One HTTP thread: scrapes are rare and cheap.
    self->exposer_ = std::make_unique<prometheus::Exposer>(address, /*num_threads=*/1);
  } catch (const std::exception& e) {
    return UnavailableError("cannot serve metrics on " + address + ": " + e.what());
  }
  self->exposer_->RegisterCollectable(self->sampler_);
  const std::vector<int> ports = self->exposer_->GetListeningPorts();
  self->port_ = ports.empty() ? 0 : ports.front();
  Logger("server")->info("Prometheus metrics on http://{}:{}/metrics",
                         address.substr(0, address.rfind(':')), self->port_);
  return self;
}

ServerMetrics::~ServerMetrics() = default;

void ServerMetrics::ObserveRpc(const std::string& method, int code, double seconds) {
  const std::string code_name(StatusCodeName(static_cast<StatusCode>(code)));
  requests_->Add({{"method", method}, {"code", code_name}}).Increment();
  durations_->Add({{"method", method}}, LatencyBuckets()).Observe(seconds);
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
ServerMetrics::NewInterceptorFactory() {
  return std::make_unique<MetricsInterceptorFactory>(this);
}

std::string ServerMetrics::Render() const {
  return prometheus::TextSerializer().Serialize(sampler_->Collect());
}

}  // namespace roomcat::server
