#ifndef ROOMCAT_SERVER_AUTH_H_
#define ROOMCAT_SERVER_AUTH_H_

// Optional bearer tokens with roles (SPEC §12). When tokens are configured,
// every RoomCategorizer call must carry `authorization: Bearer <token>`
// naming one robot or operator; sessions and uploads of a robot token must
// speak for that robot (start.robot_id), and only operator tokens may
// import, activate or retrain (relays may also export). Health checks and reflection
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

// What a token may do (options.proto, AuthOptions).
enum class Role { kRobot, kRelay, kOperator };

// Who is calling: the robot id (or operator name) of the token, or "" when
// tokens are off.
struct Caller {
  std::string robot_id;
  bool authenticated = false;  // false only when tokens are off
  bool relay = false;          // a relay or an operator: may speak for any robot
  Role role = Role::kOperator;  // when tokens are off, anyone may do anything

  // PERMISSION_DENIED when a token is in force and `robot_id` is not its robot.
  Status MaySpeakFor(std::string_view robot_id, std::string_view what) const;
  // PERMISSION_DENIED naming `rpc` unless the caller is an operator.
  Status MayAdminister(std::string_view rpc) const;
  // PERMISSION_DENIED unless an operator or a relay (followers export).
  Status MayExport() const;
};

class Authenticator {
 public:
  // `auth` must be valid (EffectiveAuthOptions: tokens_file merged, no empty
  // or shared tokens).
  explicit Authenticator(const v1::AuthOptions& auth);

  bool enabled() const { return !holder_by_token_.empty(); }

  // UNAUTHENTICATED (naming what is missing or wrong, never echoing the
  // token) unless tokens are off or the call carries a configured token.
  Result<Caller> Authenticate(const grpc::ServerContextBase& ctx) const;

 private:
  struct Holder {
    std::string name;  // robot id or operator name
    Role role;
  };
  std::map<std::string, Holder, std::less<>> holder_by_token_;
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
