// grpc.reflection.v1 beside v1alpha (issue 24): answered through the wire,
// and wire-identical to the v1alpha messages gRPC links in.

#include "server/reflection_v1.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <gtest/gtest.h>

#include "server/config.h"
#include "server/server.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

namespace pb = google::protobuf;
using grpc::reflection::v1::ServerReflectionRequest;
using grpc::reflection::v1::ServerReflectionResponse;

TEST(ReflectionV1Test, EveryMessageIsWireIdenticalToV1alpha) {
  const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
  const pb::FileDescriptor* v1 = ServerReflectionRequest::descriptor()->file();
  ASSERT_GT(v1->message_type_count(), 5);
  for (int m = 0; m < v1->message_type_count(); ++m) {
    const pb::Descriptor* ours = v1->message_type(m);
    const pb::Descriptor* alpha =
        pool->FindMessageTypeByName("grpc.reflection.v1alpha." + ours->name());
    ASSERT_NE(alpha, nullptr) << ours->name() << " (gRPC's v1alpha must be linked)";
    ASSERT_EQ(ours->field_count(), alpha->field_count()) << ours->name();
    for (int f = 0; f < ours->field_count(); ++f) {
      const pb::FieldDescriptor* a = alpha->FindFieldByName(ours->field(f)->name());
      ASSERT_NE(a, nullptr) << ours->full_name() << "." << ours->field(f)->name();
      EXPECT_EQ(a->number(), ours->field(f)->number()) << ours->field(f)->full_name();
      EXPECT_EQ(a->type(), ours->field(f)->type()) << ours->field(f)->full_name();
      EXPECT_EQ(a->label(), ours->field(f)->label()) << ours->field(f)->full_name();
    }
  }
}

TEST(ReflectionV1Test, ListsServicesAndSendsTheFileOfASymbolThroughTheWire) {
  roomcat::testing::TempDir dir;
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n");
  ASSERT_TRUE(o.ok());
  o->set_database_path((dir / "roomcat.db").string());
  auto server = RoomcatServer::Start(*o);
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  auto stub = grpc::reflection::v1::ServerReflection::NewStub((*server)->InProcessChannel());
  grpc::ClientContext ctx;
  auto stream = stub->ServerReflectionInfo(&ctx);
  ServerReflectionRequest request;
  ServerReflectionResponse response;

  request.set_list_services("");
  ASSERT_TRUE(stream->Write(request));
  ASSERT_TRUE(stream->Read(&response));
  std::vector<std::string> names;
  for (const auto& s : response.list_services_response().service()) names.push_back(s.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "roomcat.v1.RoomCategorizer"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grpc.reflection.v1.ServerReflection"),
            names.end());

  request.set_file_containing_symbol("roomcat.v1.RoomCategorizer");
  ASSERT_TRUE(stream->Write(request));
  ASSERT_TRUE(stream->Read(&response));
  ASSERT_TRUE(response.has_file_descriptor_response()) << response.ShortDebugString();
  const auto& files = response.file_descriptor_response().file_descriptor_proto();
  ASSERT_GT(files.size(), 1) << "the service file and its imports";
  pb::FileDescriptorProto last;
  ASSERT_TRUE(last.ParseFromString(files[files.size() - 1]));
  EXPECT_EQ(last.name(), "roomcat/v1/service.proto") << "imports first, the file last";

  // Asked again on the same stream, a file already sent is not sent again.
  request.set_file_by_filename("roomcat/v1/service.proto");
  ASSERT_TRUE(stream->Write(request));
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_EQ(response.file_descriptor_response().file_descriptor_proto_size(), 0);

  request.set_file_containing_symbol("roomcat.v1.NoSuchThing");
  ASSERT_TRUE(stream->Write(request));
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_EQ(response.error_response().error_code(), static_cast<int>(grpc::StatusCode::NOT_FOUND));
  EXPECT_NE(response.error_response().error_message().find("roomcat.v1.NoSuchThing"),
            std::string::npos);
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

}  // namespace
}  // namespace roomcat::server
