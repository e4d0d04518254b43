#ifndef ROOMCAT_SERVER_REFLECTION_V1_H_
#define ROOMCAT_SERVER_REFLECTION_V1_H_

// grpc.reflection.v1 (proto/grpc_reflection/v1), beside the v1alpha that
// Debian's gRPC serves: newer tools (grpcurl, Postman, grpc_cli) ask v1
// first. Answers from the generated descriptor pool: the services this
// server registers, the file defining a symbol or a file by name (with its
// dependencies, each once per stream), extensions of a type.

#include <string>
#include <vector>

#include "grpc_reflection/v1/reflection.grpc.pb.h"

namespace roomcat::server {

class ReflectionV1Service final : public grpc::reflection::v1::ServerReflection::CallbackService {
 public:
  explicit ReflectionV1Service(std::vector<std::string> services)
      : services_(std::move(services)) {}

  grpc::ServerBidiReactor<grpc::reflection::v1::ServerReflectionRequest,
                          grpc::reflection::v1::ServerReflectionResponse>*
  ServerReflectionInfo(grpc::CallbackServerContext* context) override;

  // One answer (exposed for tests); `sent` holds the files this stream has
  // already sent, which are not sent again.
  grpc::reflection::v1::ServerReflectionResponse Answer(
      const grpc::reflection::v1::ServerReflectionRequest& request,
      std::vector<std::string>* sent) const;

 private:
  std::vector<std::string> services_;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_REFLECTION_V1_H_
