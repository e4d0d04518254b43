// libFuzzer target: the Session stream handler (server/session_handler.cc)
// through a real in-process roomcatd with a small trained dictionary active.
// An input is a sequence of length-delimited SessionRequest messages; when
// bit 0 of the first byte is set a valid `start` is sent first, so the
// fuzzer reaches the scan / odometry / image-chunk / end validation quickly.
// Every stream must end with a status (a hang is a libFuzzer timeout), and
// the server must stay up for the next input.
//
// ROOMCAT_FUZZ_SEED_DIR=DIR makes the initializer write a few valid sessions
// there (seeds for the corpus), as deploy/fuzz.sh does.

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <grpcpp/grpcpp.h>

#include "client/roomcat_client.h"
#include "core/categorize/trainer.h"
#include "core/common/logging.h"
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"
#include "core/sim/dataset_builder.h"
#include "roomcat/v1/service.grpc.pb.h"
#include "server/config.h"
#include "server/server.h"
#include "storage/dictionary_store.h"

namespace {

using namespace roomcat;

constexpr int kTourScans = 30;
constexpr int kMaxMessages = 256;

struct Fixture {
  std::filesystem::path dir;
  std::unique_ptr<server::RoomcatServer> server;
  std::unique_ptr<v1::RoomCategorizer::Stub> stub;
  v1::RecordedSession example;
};

Fixture* fixture = nullptr;

[[noreturn]] void Die(const std::string& what) {
  std::cerr << "session_stream_fuzzer init: " << what << "\n";
  std::abort();
}

v1::ServerOptions Options(const std::filesystem::path& db) {
  auto o = server::ParseServerOptions(
      "listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\nmax_queued_tasks: 8\n"
      "laser { tour_length: 30 }\nsession_limits { max_scans: 200 max_images: 4 "
      "max_image_bytes: 1000000 max_session_bytes: 4000000 }\n");
  if (!o.ok()) Die(o.status().ToString());
  o->set_database_path(db.string());
  return *o;
}

// Writes `session` as the delimited messages the Session stream carries.
void WriteSeed(const std::filesystem::path& path, const v1::RecordedSession& session,
               int scans, bool with_image) {
  std::ofstream out(path, std::ios::binary);
  out.put(0);  // no automatic start: the seed carries its own
  google::protobuf::io::OstreamOutputStream stream(&out);
  v1::SessionRequest r;
  *r.mutable_start() = session.start();
  google::protobuf::util::SerializeDelimitedToZeroCopyStream(r, &stream);
  for (int i = 0; i < scans && i < session.scans_size(); ++i) {
    r.Clear();
    *r.mutable_scan() = session.scans(i);
    google::protobuf::util::SerializeDelimitedToZeroCopyStream(r, &stream);
    if (i < session.odometry_size()) {
      r.Clear();
      *r.mutable_odometry() = session.odometry(i);
      google::protobuf::util::SerializeDelimitedToZeroCopyStream(r, &stream);
    }
  }
  if (with_image && session.images_size() > 0) {
    v1::Image image = session.images(0);
    std::string bytes = image.has_encoded() ? image.encoded().data() : image.raw().data();
    if (image.has_encoded()) image.mutable_encoded()->clear_data();
    if (image.has_raw()) image.mutable_raw()->clear_data();
    const std::size_t half = bytes.size() / 2;
    r.Clear();
    auto* c = r.mutable_image_chunk();
    c->set_image_id("img0");
    c->set_offset(0);
    c->set_data(bytes.substr(0, half));
    c->set_total_bytes(bytes.size());
    *c->mutable_metadata() = image;
    google::protobuf::util::SerializeDelimitedToZeroCopyStream(r, &stream);
    r.Clear();
    c = r.mutable_image_chunk();
    c->set_image_id("img0");
    c->set_offset(half);
    c->set_data(bytes.substr(half));
    c->set_last(true);
    google::protobuf::util::SerializeDelimitedToZeroCopyStream(r, &stream);
  }
  r.Clear();
  r.mutable_end();
  google::protobuf::util::SerializeDelimitedToZeroCopyStream(r, &stream);
}

void Initialize() {
  Logger("server")->set_level(spdlog::level::err);
  Logger("core")->set_level(spdlog::level::err);
  Logger("storage")->set_level(spdlog::level::err);
  auto* f = new Fixture;
  f->dir = std::filesystem::temp_directory_path() /
           ("roomcat-session-fuzz-" + std::to_string(getpid()));
  std::filesystem::remove_all(f->dir);
  std::filesystem::create_directories(f->dir);
  sim::DatasetBuildOptions build;
  build.preset = "procedural";
  build.seed = 7;
  build.out = f->dir / "dataset";
  build.images = "generated";
  build.rooms_per_category = 1;
  build.min_images = 1;
  build.max_images = 1;
  build.threads = 1;
  build.simulation.tour.scans_per_tour = kTourScans * 2;
  if (auto m = sim::BuildDataset(build); !m.ok()) Die(m.status().ToString());
  auto dataset = sim::LoadDataset(build.out);
  if (!dataset.ok()) Die(dataset.status().ToString());
  std::vector<sim::DatasetRoom> rooms;
  for (const auto& d : dataset->room_dirs) {
    auto room = sim::LoadRoom(d);
    if (!room.ok()) Die(room.status().ToString());
    rooms.push_back(std::move(*room));
  }
  std::vector<categorize::TrainingRoom> training;
  for (const auto& r : rooms) {
    training.push_back({&r.session, *CategorySet::Default().Find(r.metadata.category())});
  }
  categorize::TrainerOptions options;
  options.runtime = server::RuntimeOptionsFrom(Options("unused"));
  ThreadPool pool({.num_threads = 1});
  auto model = categorize::TrainModel(training, CategorySet::Default(), options, &pool);
  if (!model.ok()) Die(model.status().ToString());
  const std::string dictionary = storage::SerializeDictionary(categorize::ModelToProto(*model));

  auto started = server::RoomcatServer::Start(Options(f->dir / "roomcat.db"));
  if (!started.ok()) Die(started.status().ToString());
  f->server = std::move(*started);
  client::RoomcatClient c(f->server->InProcessChannel(), {.deadline_s = 120});
  auto info = c.ImportDictionary(dictionary, {});
  if (!info.ok()) Die(info.status().ToString());
  if (auto a = c.ActivateDictionary(info->version()); !a.ok()) Die(a.status().ToString());
  f->stub = v1::RoomCategorizer::NewStub(f->server->InProcessChannel());
  f->example = sensor::ToProto(rooms.front().session);
  f->example.mutable_start()->clear_category();
  f->example.mutable_start()->set_robot_id("fuzz");
  fixture = f;

  if (const char* seeds = std::getenv("ROOMCAT_FUZZ_SEED_DIR"); seeds != nullptr && *seeds) {
    std::filesystem::create_directories(seeds);
    const std::filesystem::path d(seeds);
    WriteSeed(d / "seed-start-end", f->example, 0, false);
    WriteSeed(d / "seed-scans", f->example, 5, false);
    WriteSeed(d / "seed-tour", f->example, kTourScans + 2, false);
    WriteSeed(d / "seed-image", f->example, 2, true);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  Initialize();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::vector<v1::SessionRequest> requests;
  if (data[0] & 1) {
    v1::SessionRequest start;
    *start.mutable_start() = fixture->example.start();
    requests.push_back(std::move(start));
  }
  google::protobuf::io::ArrayInputStream raw(data + 1, static_cast<int>(size - 1));
  while (static_cast<int>(requests.size()) < kMaxMessages) {
    v1::SessionRequest r;
    bool clean_eof = false;
    if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&r, &raw, &clean_eof)) break;
    requests.push_back(std::move(r));
  }
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = fixture->stub->Session(&ctx);
  // Updates are read while requests are written, as a robot's client does: a
  // server that answers mid-stream (an error after the first bad message)
  // must not depend on the client reading only after WritesDone.
  std::thread reader([&stream] {
    v1::SessionUpdate update;
    while (stream->Read(&update)) {
    }
  });
  for (const auto& r : requests) {
    if (!stream->Write(r)) break;
  }
  stream->WritesDone();
  reader.join();
  const grpc::Status status = stream->Finish();
  // A deadline here means the server stopped answering: a hang, not bad input.
  if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) std::abort();
  return 0;
}
