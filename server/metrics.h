#ifndef ROOMCAT_SERVER_METRICS_H_
#define ROOMCAT_SERVER_METRICS_H_

// Prometheus metrics (SPEC §12, config `metrics_address`): every gRPC call is
// counted by method and status code and timed into a latency histogram by a
// server interceptor, so no handler has to remember to; the compute queue,
// active sessions and the active dictionary are sampled when scraped.
//
//   roomcat_rpc_requests_total{method, code}   counter
//   roomcat_rpc_duration_seconds{method}       histogram (first byte to status)
//   roomcat_compute_queue_depth                gauge: tasks waiting for the pool
//   roomcat_compute_queue_capacity             gauge: max_queued_tasks
//   roomcat_compute_threads                    gauge
//   roomcat_active_sessions                    gauge: open Session streams
//   roomcat_dictionary_info{version}           gauge 1 for the active version
//
// and on a follower (upstream_address set; docs/spec.md §12):
//
//   roomcat_follower_upstream_connected        gauge 1 while the watch stream is open
//   roomcat_follower_behind                    gauge 1 when not connected, or the
//                                              upstream's active version is not ours
//   roomcat_follower_upstream_contact_age_seconds
//                                              gauge: 0 while connected, else since
//                                              the upstream was last reachable

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/support/server_interceptor.h>

#include "core/common/status.h"

namespace prometheus {
class Exposer;
class Registry;
template <typename T>
class Family;
class Counter;
class Histogram;
}  // namespace prometheus

namespace roomcat::server {

// A follower's view of its upstream, as the scrape shows it.
struct UpstreamGauges {
  bool connected = false;
  bool behind = false;
  double contact_age_s = 0;
};

// What the scrape reads from the running server (called on the exposer's
// HTTP thread; each must be thread-safe and cheap).
struct MetricSources {
  std::function<double()> queue_depth;
  std::function<double()> queue_capacity;
  std::function<double()> compute_threads;
  std::function<double()> active_sessions;
  std::function<std::string()> dictionary_version;
  std::function<UpstreamGauges()> upstream;  // unset on a server that follows none
};

class ServerMetrics {
 public:
  // Serves /metrics over HTTP on `address` (host:port; port 0 picks one).
  // UNAVAILABLE naming the address when it cannot listen.
  static Result<std::unique_ptr<ServerMetrics>> Start(const std::string& address,
                                                      MetricSources sources);
  ~ServerMetrics();

  // The bound HTTP port.
  int port() const { return port_; }

  // One call finished (also used by the interceptor).
  void ObserveRpc(const std::string& method, int code, double seconds);

  // For grpc::ServerBuilder::experimental().SetInterceptorCreators.
  std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> NewInterceptorFactory();

  // The text exposition of everything (what /metrics returns).
  std::string Render() const;

 private:
  ServerMetrics() = default;

  std::shared_ptr<prometheus::Registry> registry_;
  class Sampler;
  std::shared_ptr<Sampler> sampler_;
  prometheus::Family<prometheus::Counter>* requests_ = nullptr;
  prometheus::Family<prometheus::Histogram>* durations_ = nullptr;
  std::unique_ptr<prometheus::Exposer> exposer_;
  int port_ = 0;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_METRICS_H_
