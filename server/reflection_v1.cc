#include "server/reflection_v1.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <algorithm>
#include <mutex>

namespace roomcat::server {
namespace {

namespace pb = google::protobuf;
using grpc::reflection::v1::ServerReflectionRequest;
using grpc::reflection::v1::ServerReflectionResponse;

void SetError(ServerReflectionResponse* r, grpc::StatusCode code, const std::string& message) {
  r->mutable_error_response()->set_error_code(static_cast<int>(code));
  r->mutable_error_response()->set_error_message(message);
}

// `file` and what it imports, dependencies first, skipping files in `sent`.
void AddFile(const pb::FileDescriptor* file, std::vector<std::string>* sent,
             ServerReflectionResponse* r) {
  if (std::find(sent->begin(), sent->end(), file->name()) != sent->end()) return;
  sent->push_back(file->name());
  for (int i = 0; i < file->dependency_count(); ++i) AddFile(file->dependency(i), sent, r);
  pb::FileDescriptorProto proto;
  file->CopyTo(&proto);
  proto.SerializeToString(r->mutable_file_descriptor_response()->add_file_descriptor_proto());
}

class ReflectionReactor
    : public grpc::ServerBidiReactor<ServerReflectionRequest, ServerReflectionResponse> {
 public:
  explicit ReflectionReactor(const ReflectionV1Service* service) : service_(service) {
    StartRead(&request_);
  }
  void OnReadDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status::OK);
      return;
    }
    response_ = service_->Answer(request_, &sent_);
    StartWrite(&response_);
  }
  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "client stopped reading"));
      return;
    }
    StartRead(&request_);
  }
  void OnDone() override { delete this; }

 private:
  const ReflectionV1Service* service_;
  ServerReflectionRequest request_;
  ServerReflectionResponse response_;
  std::vector<std::string> sent_;
};

}  // namespace

grpc::ServerBidiReactor<ServerReflectionRequest, ServerReflectionResponse>*
ReflectionV1Service::ServerReflectionInfo(grpc::CallbackServerContext*) {
  return new ReflectionReactor(this);
}

ServerReflectionResponse ReflectionV1Service::Answer(const ServerReflectionRequest& request,
                                                     std::vector<std::string>* sent) const {
  const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
  ServerReflectionResponse r;
  r.set_valid_host(request.host());
  *r.mutable_original_request() = request;
  switch (request.message_request_case()) {
    case ServerReflectionRequest::kListServices:
      for (const std::string& s : services_) {
        r.mutable_list_services_response()->add_service()->set_name(s);
      }
      break;
    case ServerReflectionRequest::kFileByFilename: {
      const pb::FileDescriptor* f = pool->FindFileByName(request.file_by_filename());
      if (f == nullptr) {
        SetError(&r, grpc::StatusCode::NOT_FOUND, "no file " + request.file_by_filename());
      } else {
        AddFile(f, sent, &r);
        r.mutable_file_descriptor_response();
      }
      break;
    }
    case ServerReflectionRequest::kFileContainingSymbol: {
      const pb::FileDescriptor* f = pool->FindFileContainingSymbol(request.file_containing_symbol());
      if (f == nullptr) {
        SetError(&r, grpc::StatusCode::NOT_FOUND,
                 "no symbol " + request.file_containing_symbol());
      } else {
        AddFile(f, sent, &r);
        r.mutable_file_descriptor_response();
      }
      break;
    }
    case ServerReflectionRequest::kFileContainingExtension: {
      const auto& e = request.file_containing_extension();
      const pb::Descriptor* type = pool->FindMessageTypeByName(e.containing_type());
      const pb::FieldDescriptor* ext =
          type == nullptr ? nullptr : pool->FindExtensionByNumber(type, e.extension_number());
      if (ext == nullptr) {
        SetError(&r, grpc::StatusCode::NOT_FOUND,
                 "no extension " + std::to_string(e.extension_number()) + " of " +
                     e.containing_type());
      } else {
        AddFile(ext->file(), sent, &r);
        r.mutable_file_descriptor_response();
      }
      break;
    }
    case ServerReflectionRequest::kAllExtensionNumbersOfType: {
      const pb::Descriptor* type = pool->FindMessageTypeByName(request.all_extension_numbers_of_type());
      if (type == nullptr) {
        SetError(&r, grpc::StatusCode::NOT_FOUND,
                 "no type " + request.all_extension_numbers_of_type());
      } else {
        std::vector<const pb::FieldDescriptor*> extensions;
        pool->FindAllExtensions(type, &extensions);
        auto* out = r.mutable_all_extension_numbers_response();
        out->set_base_type_name(type->full_name());
        for (const auto* x : extensions) out->add_extension_number(x->number());
      }
      break;
    }
    case ServerReflectionRequest::MESSAGE_REQUEST_NOT_SET:
      SetError(&r, grpc::StatusCode::INVALID_ARGUMENT, "the request names no question");
      break;
  }
  return r;
}

}  // namespace roomcat::server
