#include "server/auth.h"

#include <algorithm>
#include <set>

namespace roomcat::server {
namespace {

constexpr std::string_view kBearer = "Bearer ";

Status UnauthenticatedError(std::string message) {
  return Status(StatusCode::kUnauthenticated, std::move(message));
}

// Compares without an early exit on the first differing byte, so the time
// taken does not tell an attacker how much of a guessed token was right.
bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

}  // namespace

Status Caller::MaySpeakFor(std::string_view robot, std::string_view what) const {
  if (!authenticated || relay || robot == robot_id) return Status::Ok();
  return Status(StatusCode::kPermissionDenied, std::string(what) + " is for robot '" + std::string(robot) +
                               "' but the call's token belongs to robot '" + robot_id + "'");
}

Status Caller::MayAdminister(std::string_view rpc) const {
  if (!authenticated || role == Role::kOperator) return Status::Ok();
  return Status(StatusCode::kPermissionDenied,
                std::string(rpc) + " needs an operator token; the call's token belongs to " +
                    (role == Role::kRelay ? "relay" : "robot") + " '" + robot_id + "'");
}

Status Caller::MayExport() const {
  if (!authenticated || role != Role::kRobot) return Status::Ok();
  return MayAdminister("ExportDictionary");
}

Authenticator::Authenticator(const v1::AuthOptions& auth) {
  const std::set<std::string> relays(auth.relay_robots().begin(), auth.relay_robots().end());
  for (const auto& [robot, token] : auth.robot_tokens()) {
    holder_by_token_[token] = {robot, relays.contains(robot) ? Role::kRelay : Role::kRobot};
  }
  for (const auto& [name, token] : auth.operator_tokens()) {
    holder_by_token_[token] = {name, Role::kOperator};
  }
}

Result<Caller> Authenticator::Authenticate(const grpc::ServerContextBase& ctx) const {
  if (!enabled()) return Caller{};
  const auto& metadata = ctx.client_metadata();
  const auto found = metadata.find("authorization");
  if (found == metadata.end()) {
    return UnauthenticatedError(
        "this roomcatd requires a robot token: send 'authorization: Bearer <token>' "
        "(roomcat --token TOKEN)");
  }
  const std::string_view header(found->second.data(), found->second.size());
  if (header.substr(0, kBearer.size()) != kBearer) {
    return UnauthenticatedError("the authorization header is not 'Bearer <token>'");
  }
  const std::string_view token = header.substr(kBearer.size());
  // Scan every token (no early exit) so timing does not reveal a match.
  const Holder* holder = nullptr;
  for (const auto& [known, h] : holder_by_token_) {
    if (ConstantTimeEquals(known, token)) holder = &h;
  }
  if (holder == nullptr) return UnauthenticatedError("unknown token");
  return Caller{.robot_id = holder->name,
                .authenticated = true,
                .relay = holder->role != Role::kRobot,
                .role = holder->role};
}

}  // namespace roomcat::server
