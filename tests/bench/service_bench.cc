// The service end to end, in process (no network stack in the figures):
// one robot session of a 225-scan tour + 20 images through the Session RPC,
// sessions per minute at 1/2/4 concurrent robots, and server memory per open
// session. The dictionary is trained once on a small procedural dataset
// (2 rooms per category), so figures are for a small dictionary; matching
// cost grows with its size (see the matching section).
//
//   build/tests/bench/roomcat_service_bench --benchmark_min_time=1
//
// BM_PacedSession streams the same rooms in real time (issue 29): scans and
// odometry at their stamps, the 20 images one every 1.125 s, and reports
// the time from `end` to the final answer as counters; an iteration lasts
// the room's visit (22.5 s per 225-scan tour, rooms have 1-3 tours):
//
//   build/tests/bench/roomcat_service_bench --benchmark_filter=Paced

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <thread>

#include <benchmark/benchmark.h>

#include "client/roomcat_client.h"
#include "core/categorize/trainer.h"
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"
#include "server/config.h"
#include "server/server.h"
#include "storage/dictionary_store.h"
#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

constexpr int kTourScans = 225;
constexpr int kImagesPerRoom = 20;

double RssMiB() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0;
}

// Built once: the dataset, a trained dictionary and a server with it active.
struct World {
  testing::TempDir dir;
  std::vector<v1::RecordedSession> rooms;
  std::unique_ptr<RoomcatServer> server;
  double train_s = 0;

  World() {
    auto built = testing::BuildProceduralRooms(dir / "dataset", {.seed = 3,
                                                                 .min_images = kImagesPerRoom,
                                                                 .max_images = kImagesPerRoom,
                                                                 .scans_per_tour = kTourScans});
    if (!built.ok()) Die(built.status());
    const std::vector<sim::DatasetRoom> loaded = std::move(*built);
    auto options = ParseServerOptions("listen_address: \"127.0.0.1:0\"\n");
    if (!options.ok()) Die(options.status());
    options->set_database_path((dir / "roomcat.db").string());
    categorize::TrainerOptions trainer;
    trainer.runtime = RuntimeOptionsFrom(*options);
    const std::vector<categorize::TrainingRoom> training = testing::TrainingRoomsOf(loaded);
    ThreadPool pool(ThreadPoolOptions{});
    const auto t0 = std::chrono::steady_clock::now();
    auto model = categorize::TrainModel(training, CategorySet::Default(), trainer, &pool);
    if (!model.ok()) Die(model.status());
    train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& r : loaded) {
      v1::RecordedSession s = sensor::ToProto(r.session);
      s.mutable_start()->clear_category();
      rooms.push_back(std::move(s));
    }
    auto started = RoomcatServer::Start(*options);
    if (!started.ok()) Die(started.status());
    server = std::move(*started);
    client::RoomcatClient c(server->InProcessChannel(), {.deadline_s = 300});
    auto info = c.ImportDictionary(storage::SerializeDictionary(categorize::ModelToProto(*model)), {});
    if (!info.ok()) Die(info.status());
    if (auto a = c.ActivateDictionary(info->version()); !a.ok()) Die(a.status());
  }

  [[noreturn]] static void Die(const Status& s) {
    fprintf(stderr, "service bench setup failed: %s\n", s.ToString().c_str());
    std::exit(1);
  }
};

World& TheWorld() {
  static World* const world = new World();
  return *world;
}

// One session per iteration and thread; robots take rooms round robin.
void BM_Session(benchmark::State& state) {
  World& world = TheWorld();
  client::RoomcatClient c(world.server->InProcessChannel(), {.deadline_s = 600});
  std::size_t next = static_cast<std::size_t>(state.thread_index());
  int64_t sessions = 0, lmvgs = 0, images = 0;
  for (auto _ : state) {
    v1::RecordedSession room = world.rooms[next % world.rooms.size()];
    room.mutable_start()->set_robot_id("bench-" + std::to_string(state.thread_index()));
    room.mutable_start()->set_session_id("s-" + std::to_string(state.thread_index()) + "-" +
                                         std::to_string(sessions));
    next += static_cast<std::size_t>(state.threads());
    int updates = 0;
    auto answer = c.StreamSession(room, [&](const v1::SessionUpdate&) { ++updates; });
    if (!answer.ok()) {
      state.SkipWithError(answer.status().ToString().c_str());
      return;
    }
    ++sessions;
    images += room.images_size();
    lmvgs += updates;
  }
  state.counters["sessions_per_min"] =
      benchmark::Counter(static_cast<double>(sessions) * 60, benchmark::Counter::kIsRate);
  state.counters["scans"] = benchmark::Counter(kTourScans, benchmark::Counter::kAvgThreads);
  state.counters["images"] = benchmark::Counter(kImagesPerRoom, benchmark::Counter::kAvgThreads);
  if (state.thread_index() == 0) state.counters["train_s"] = world.train_s;
}
BENCHMARK(BM_Session)->Unit(benchmark::kMillisecond)->UseRealTime()->Threads(1)->Threads(2)->Threads(4);

// A robot in real time: each iteration is one visit paced by the recorded
// stamps (22.5 s per 225-scan tour at 10 Hz), the 20 images one every
// 1.125 s (they fit a one-tour visit); the figures are end→answer (client side)
// and the share of sessions answered within 2 s of `end`. Wall time per
// iteration is the visit, not the work: read the counters.
void BM_PacedSession(benchmark::State& state) {
  World& world = TheWorld();
  client::RoomcatClient c(world.server->InProcessChannel(), {.deadline_s = 600});
  constexpr double kImageEveryS = 22.5 / kImagesPerRoom;
  std::size_t next = static_cast<std::size_t>(state.thread_index());
  int64_t sessions = 0, within = 0;
  double sum_s = 0, max_s = 0, server_sum_s = 0, lag_s = 0;
  for (auto _ : state) {
    v1::RecordedSession room = world.rooms[next % world.rooms.size()];
    room.mutable_start()->set_robot_id("paced-" + std::to_string(state.thread_index()));
    room.mutable_start()->set_session_id("p-" + std::to_string(state.thread_index()) + "-" +
                                         std::to_string(sessions));
    next += static_cast<std::size_t>(state.threads());
    const client::SessionSchedule schedule = client::RealtimeSchedule(room, kImageEveryS);
    auto answer = c.StreamScheduled(schedule);
    if (!answer.ok()) {
      state.SkipWithError(answer.status().ToString().c_str());
      return;
    }
    ++sessions;
    sum_s += answer->end_to_answer_s;
    max_s = std::max(max_s, answer->end_to_answer_s);
    server_sum_s += answer->final.latency_ms() / 1000.0;
    lag_s = std::max(lag_s, answer->max_send_lag_s);
    within += answer->end_to_answer_s <= 2.0 ? 1 : 0;
  }
  const double n = static_cast<double>(std::max<int64_t>(sessions, 1));
  state.counters["end_to_answer_s"] = benchmark::Counter(sum_s / n, benchmark::Counter::kAvgThreads);
  state.counters["end_to_answer_max_s"] = benchmark::Counter(max_s, benchmark::Counter::kAvgThreads);
  state.counters["server_latency_s"] =
      benchmark::Counter(server_sum_s / n, benchmark::Counter::kAvgThreads);
  state.counters["within_2s"] =
      benchmark::Counter(static_cast<double>(within) / n, benchmark::Counter::kAvgThreads);
  state.counters["send_lag_max_s"] = benchmark::Counter(lag_s, benchmark::Counter::kAvgThreads);
}
BENCHMARK(BM_PacedSession)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(2)
    ->Threads(1)
    ->Threads(4);

// Server memory per open session: N sessions that have sent their start and
// a whole 225-scan tour but not `end`, RSS before and while open (images
// add their encoded bytes until processed, bounded by max_image_bytes). In process, so RSS includes the client side's copies of the
// messages in flight (small: gRPC frees them once sent).
void BM_MemoryPerOpenSession(benchmark::State& state) {
  World& world = TheWorld();
  const int n = static_cast<int>(state.range(0));
  auto stub = v1::RoomCategorizer::NewStub(world.server->InProcessChannel());
  for (auto _ : state) {
    const double before = RssMiB();
    std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
    std::vector<std::unique_ptr<grpc::ClientReaderWriter<v1::SessionRequest, v1::SessionUpdate>>>
        streams;
    for (int i = 0; i < n; ++i) {
      const v1::RecordedSession& room = world.rooms[i % world.rooms.size()];
      contexts.push_back(std::make_unique<grpc::ClientContext>());
      streams.push_back(stub->Session(contexts.back().get()));
      v1::SessionRequest r;
      *r.mutable_start() = room.start();
      r.mutable_start()->set_session_id("mem-" + std::to_string(i));
      streams.back()->Write(r);
      for (const auto& scan : room.scans()) {
        *r.mutable_scan() = scan;
        streams.back()->Write(r);
      }
    }
    // Let the server take in what was sent (its reads run on gRPC threads).
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const double during = RssMiB();
    for (auto& ctx : contexts) ctx->TryCancel();
    for (auto& s : streams) s->Finish().ok();
    state.counters["rss_before_MiB"] = before;
    state.counters["rss_open_MiB"] = during;
    state.counters["MiB_per_session"] = (during - before) / n;
  }
}
BENCHMARK(BM_MemoryPerOpenSession)->Arg(16)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roomcat::server

BENCHMARK_MAIN();
