#ifndef ROOMCAT_SERVER_AUTH_H_
#define ROOMCAT_SERVER_AUTH_H_

// Optional per-robot bearer tokens (SPEC §12). When `auth.robot_tokens` is
// configured, every RoomCategorizer call must carry
// `authorization: Bearer <token>` naming one robot; sessions and uploads must
// then speak for that robot (start.robot_id). Health checks and reflection
// stay open so load balancers and probes work without secrets.
//
// gRPC's AuthMetadataProcessor only runs on secure credentials, and tokens
// are also useful on a loopback or VPN link without TLS, so the check lives
// in the service: each handler asks the Authenticator first and answers
// UNAUTHENTICATED / PERMISSION_DENIED before any work or storage happens.

#include <map>
#include <set>
#include <string>
#include <string_view>

#include <grpcpp/grpcpp.h>

#include "core/common/status.h"
#include "roomcat/v1/options.pb.h"

namespace roomcat::server {

// Who is calling: the robot id of the token, or "" when tokens are off.
struct Caller {
  std::string robot_id;
  bool authenticated = false;  // false only when tokens are off
  bool relay = false;          // auth.relay_robots: may speak for any robot

  // PERMISSION_DENIED when a token is in force and `robot_id` is not its robot.
  Status MaySpeakFor(std::string_view robot_id, std::string_view what) const;
};

class Authenticator {
 public:
  // `auth` must be valid (ValidateServerOptions: no empty or shared tokens).
  explicit Authenticator(const v1::AuthOptions& auth);

  bool enabled() const { return !robot_by_token_.empty(); }

  // UNAUTHENTICATED (naming what is missing or wrong, never echoing the
  // token) unless tokens are off or the call carries a configured token.
  Result<Caller> Authenticate(const grpc::ServerContextBase& ctx) const;

 private:
  std::map<std::string, std::string, std::less<>> robot_by_token_;
  std::set<std::string, std::less<>> relays_;
};

// Reactors that end a streaming call at once with `status` (used for calls
// refused before any handler state exists).
template <class Request, class Response>
class RejectedBidiReactor : public grpc::ServerBidiReactor<Request, Response> {
 public:
  explicit RejectedBidiReactor(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

template <class Request>
class RejectedReadReactor : public grpc::ServerReadReactor<Request> {
 public:
  explicit RejectedReadReactor(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

template <class Response>
class RejectedWriteReactor : public grpc::ServerWriteReactor<Response> {
 public:
  explicit RejectedWriteReactor(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_AUTH_H_
