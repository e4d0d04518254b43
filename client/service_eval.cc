#include "client/service_eval.h"

#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include <google/protobuf/text_format.h>

#include "client/parse_number.h"
#include "client/progress.h"
#include "client/roomcat_client.h"
#include "client/server_commands.h"
#include "client/vision_model.h"
#include "core/categorize/model.h"
#include "core/categorize/trainer.h"
#include "core/common/categories.h"
#include "core/common/subprocess.h"
#include "core/eval/folds.h"
#include "core/eval/metrics.h"
#include "core/eval/report.h"
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"
#include "proto/deterministic.h"

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using categorize::Distribution;

constexpr char kUsage[] =
    "usage: roomcat eval --experiment service --dataset DIR --out DIR [--folds flat:K]\n"
    "                    [--fold-seed S] [--vision-model builtin|yolo|FILE ...]\n"
    "                    [--max-images-per-room N] [--max-images M] [--threads T]\n"
    "                    [--roomcatd PATH] [--fold F] [--incremental B]\n"
    "                    [--vision-method greedy|mcabe]\n"
    "  Per fold (default 5 folds by flat): trains a dictionary as `roomcat train`\n"
    "  does, starts a roomcatd on loopback with a fresh store (--roomcatd, default\n"
    "  the one built beside this roomcat, or $ROOMCATD), imports and activates\n"
    "  it, and streams every test room through the Session RPC (its first M\n"
    "  images with --max-images, else all; --max-images-per-room N: what\n"
    "  training uses, as roomcat train's flag). Writes\n"
    "  report.md (Msr / Acc / Std of laser, vision and fused, through the wire\n"
    "  and in process) and predictions.tsv to --out. --fold F runs fold F only.\n"
    "  --incremental B (paper §5.2, through the service): the fold's training\n"
    "  flats split into B seeded batches (the first holds every category); the\n"
    "  first is uploaded and retrained from\n"
    "  scratch, each next one uploaded and retrained incrementally, the held-out\n"
    "  rooms categorized after each version, and a from-scratch retrain on all\n"
    "  B batches beside them (report.md, incremental.tsv). --vision-method: the\n"
    "  vision dictionary of training and of the server's Retrain (default as\n"
    "  `roomcat train`: greedy).\n";

struct Args {
  fs::path dataset, out, roomcatd;
  eval::FoldPlan folds;
  uint64_t fold_seed = 1;
  VisionModelArgs vision;
  long max_images_per_room = -1;
  long max_images = -1;  // images streamed per test room (-1: all)
  long threads = 2;
  long only_fold = 0;    // 1-based; 0: every fold
  long incremental = 0;  // batches (>= 2), 0: train once per fold
  std::string vision_method;  // "" = roomcat train's default
};

Result<Args> Parse(const std::vector<std::string>& args) {
  Args a;
  a.folds.scheme = eval::FoldScheme::kLeaveOneFlatOut;
  a.folds.k = 5;
  for (std::size_t i = 0; i < args.size(); ++i) {
    RC_ASSIGN_OR_RETURN(const bool vision, ParseVisionModelFlag(args, &i, &a.vision));
    if (vision) continue;
    const std::string& f = args[i];
    if (i + 1 >= args.size()) return InvalidArgumentError(f + " needs a value");
    const std::string& v = args[++i];
    if (f == "--experiment") {
      if (v != "service") return InvalidArgumentError("--experiment " + v + " is not service");
    } else if (f == "--dataset") {
      a.dataset = v;
    } else if (f == "--out") {
      a.out = v;
    } else if (f == "--roomcatd") {
      a.roomcatd = v;
    } else if (f == "--folds") {
      RC_ASSIGN_OR_RETURN(a.folds, eval::ParseFoldPlan(v));
      if (a.folds.scheme != eval::FoldScheme::kLeaveOneFlatOut || a.folds.k < 2) {
        return InvalidArgumentError("--folds " + v +
                                    ": the service experiment needs flat:K with K >= 2 (one "
                                    "server per fold)");
      }
    } else if (f == "--fold-seed") {
      long s = 0;
      if (!ParseNumber(v, &s) || s < 0) return InvalidArgumentError("--fold-seed " + v);
      a.fold_seed = static_cast<uint64_t>(s);
    } else if (f == "--max-images-per-room") {
      if (!ParseNumber(v, &a.max_images_per_room) || a.max_images_per_room < 0) {
        return InvalidArgumentError("--max-images-per-room " + v + ": a whole number >= 0");
      }
    } else if (f == "--max-images") {
      if (!ParseNumber(v, &a.max_images) || a.max_images < 0) {
        return InvalidArgumentError("--max-images " + v + ": a whole number >= 0");
      }
    } else if (f == "--fold") {
      if (!ParseNumber(v, &a.only_fold) || a.only_fold < 1) {
        return InvalidArgumentError("--fold " + v + ": a fold number >= 1");
      }
    } else if (f == "--incremental") {
      if (!ParseNumber(v, &a.incremental) || a.incremental < 2) {
        return InvalidArgumentError("--incremental " + v + ": a number of batches >= 2");
      }
    } else if (f == "--vision-method") {
      auto m = categorize::ParseDictionaryMethod(v);
      if (!m.ok() || *m == categorize::DictionaryMethod::kAffinityPropagation) {
        return InvalidArgumentError("--vision-method " + v + ": greedy or mcabe");
      }
      a.vision_method = v;
    } else if (f == "--threads") {
      if (!ParseNumber(v, &a.threads) || a.threads < 1) {
        return InvalidArgumentError("--threads " + v + ": a whole number >= 1");
      }
    } else {
      return InvalidArgumentError("unknown argument '" + f + "'");
    }
  }
  if (a.dataset.empty() || a.out.empty()) {
    return InvalidArgumentError("--dataset and --out are required");
  }
  if (a.only_fold > a.folds.k) {
    return InvalidArgumentError("--fold " + std::to_string(a.only_fold) + ": there are only " +
                                std::to_string(a.folds.k) + " folds");
  }
  if (a.roomcatd.empty()) {
    if (const char* env = std::getenv("ROOMCATD"); env != nullptr && *env) {
      a.roomcatd = env;
    } else {
      std::error_code ec;
      const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
      // build/client/roomcat → build/server/roomcatd
      if (!ec) a.roomcatd = exe.parent_path().parent_path() / "server" / "roomcatd";
    }
  }
  if (!fs::exists(a.roomcatd)) {
    return NotFoundError("no roomcatd at '" + a.roomcatd.string() +
                         "' (give --roomcatd PATH or set ROOMCATD)");
  }
  return a;
}

// A folder removed with everything in it when this goes out of scope.
class ScratchDir {
 public:
  static Result<ScratchDir> Create() {
    std::string tmpl = (fs::temp_directory_path() / "roomcat-service-eval-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) {
      return Status(StatusCode::kInternal, "cannot create a temporary folder under " +
                                               fs::temp_directory_path().string());
    }
    return ScratchDir(tmpl);
  }
  ScratchDir(ScratchDir&& o) noexcept : path_(std::move(o.path_)) { o.path_.clear(); }
  ScratchDir(const ScratchDir&) = delete;
  ~ScratchDir() {
    if (path_.empty()) return;
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  explicit ScratchDir(fs::path p) : path_(std::move(p)) {}
  fs::path path_;
};

// One roomcatd on loopback: started, its address read from its first line,
// stopped with SIGTERM (SIGKILL after a grace period) when destroyed.
class LoopbackServer {
 public:
  static Result<std::unique_ptr<LoopbackServer>> Start(const fs::path& binary,
                                                       const fs::path& dir,
                                                       const std::string& config) {
    auto s = std::unique_ptr<LoopbackServer>(new LoopbackServer);
    s->log_ = dir / "roomcatd.log";
    const fs::path conf = dir / "roomcatd.conf";
    {
      std::ofstream out(conf);
      out << config;
      if (!out) return InternalError("cannot write " + conf.string());
    }
    RC_ASSIGN_OR_RETURN(s->process_,
                        ChildProcess::Start({binary.string(), "--config", conf.string(), "--listen",
                                             "127.0.0.1:0", "--db", (dir / "roomcat.db").string()},
                                            {.stderr_path = s->log_.string()}));
    // The line "roomcatd listening on HOST:PORT", within 60 s.
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    const std::string prefix = "roomcatd listening on ";
    while (Clock::now() < deadline) {
      const auto line = s->process_->ReadLine(
          std::chrono::duration<double>(deadline - Clock::now()).count());
      if (!line) break;
      if (line->rfind(prefix, 0) == 0) {
        s->address_ = line->substr(prefix.size());
        return s;
      }
    }
    return Status(StatusCode::kUnavailable,
                  "roomcatd did not start (" + binary.string() + "): " + s->LastLog());
  }

  ~LoopbackServer() {
    if (process_) process_->Stop(/*grace_s=*/20);
  }

  const std::string& address() const { return address_; }
  bool Alive() const { return process_ && process_->Running(); }
  // The server's last log lines, for an error message.
  std::string LastLog(int lines = 8) const {
    std::ifstream in(log_);
    std::deque<std::string> last;
    for (std::string l; std::getline(in, l);) {
      last.push_back(l);
      if (static_cast<int>(last.size()) > lines) last.pop_front();
    }
    std::string out = "last log lines of roomcatd:";
    for (const auto& l : last) out += "\n  " + l;
    return last.empty() ? "roomcatd logged nothing" : out;
  }

 private:
  LoopbackServer() = default;
  std::unique_ptr<ChildProcess> process_;
  fs::path log_;
  std::string address_;
};

std::string QuotedText(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

// One room's answers: through the wire, and in process.
struct RoomResult {
  int fold = 0;
  std::string room, flat, truth;
  CategoryId label = -1;
  v1::Categorization wire;
  categorize::RoomAnswer local;
};

Distribution DistributionOf(const v1::CategoryDistribution& d, int k) {
  if (!d.available()) return Distribution::Unavailable(k);
  Distribution out{std::vector<double>(k, 0.0), true};
  for (int c = 0; c < k && c < d.probabilities_size(); ++c) out.p[c] = d.probabilities(c).probability();
  return out;
}

CategoryId MapOf(const Distribution& d) { return d.available ? d.Map() : -1; }

std::string F2(double x) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2) << x;
  return o.str();
}


// The copy of a test room that is streamed: its first `max_images` images
// (all when < 0); the room itself stays whole for the other folds' training.
sensor::RoomSession TestCopy(const sim::DatasetRoom& room, long max_images) {
  sensor::RoomSession sent = room.session;
  if (max_images >= 0 && static_cast<long>(sent.images.size()) > max_images) {
    sent.images.resize(static_cast<std::size_t>(max_images));
  }
  return sent;
}

// Msr / Acc / Std of one answer over `results`.
Result<eval::Measures> MeasureOf(const std::vector<RoomResult>& results, int k,
                                 const std::function<Distribution(const RoomResult&)>& of,
                                 std::vector<double>* recalls = nullptr) {
  eval::ConfusionMatrix m(k);
  for (const RoomResult& r : results) RC_RETURN_IF_ERROR(m.Add(r.label, MapOf(of(r))));
  if (recalls != nullptr) {
    recalls->clear();
    for (int c = 0; c < k; ++c) recalls->push_back(m.Percent(c, c));
  }
  return eval::ComputeMeasures(m);
}

// A fresh roomcatd on loopback in its own scratch folder, and a client of it.
struct ServedFold {
  ScratchDir scratch;
  std::unique_ptr<LoopbackServer> server;
  std::unique_ptr<RoomcatClient> client;
  std::string name;  // "fold F/K", for every error
  // `s` with the fold's name and the server's last log lines.
  Status WithLog(const Status& s) const {
    // A server that went away is reaped a moment after its connections drop.
    bool alive = server->Alive();
    for (int i = 0; alive && s.code() == StatusCode::kUnavailable && i < 50; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      alive = server->Alive();
    }
    return Status(s.code(), name + ": " + s.message() + (alive ? "" : " (roomcatd died)") + "\n" +
                                server->LastLog());
  }
};

Result<ServedFold> Serve(const fs::path& roomcatd, const std::string& config, const std::string& name) {
  RC_ASSIGN_OR_RETURN(ScratchDir scratch, ScratchDir::Create());
  auto server = LoopbackServer::Start(roomcatd, scratch.path(), config);
  if (!server.ok()) return server.status().WithContext(name);
  ClientOptions co;
  co.address = (*server)->address();
  co.deadline_s = 3600;  // a room's or a retrain's work, not a network round trip
  auto client = RoomcatClient::Connect(co);
  if (!client.ok()) return client.status().WithContext(name);
  return ServedFold{std::move(scratch), std::move(*server), std::move(*client), name};
}

// Streams the fold's test rooms through `served` (and, when `runtime` is
// given, through it in process), appending to `results`.
Status StreamTestRooms(const ServedFold& served, const std::vector<sim::DatasetRoom>& rooms,
                       const std::vector<int>& labels, const eval::Fold& fold, int fold_index,
                       long max_images, const categorize::ModelRuntime* runtime,
                       const std::string& what, std::vector<RoomResult>* results) {
  ProgressBar bar(served.name + ": " + what + " " + std::to_string(fold.test.size()) + " rooms");
  for (std::size_t t = 0; t < fold.test.size(); ++t) {
    const sim::DatasetRoom& room = rooms[fold.test[t]];
    const sensor::RoomSession sent = TestCopy(room, max_images);
    v1::RecordedSession recorded = sensor::ToProto(sent);
    recorded.mutable_start()->clear_category();  // the server must not see the answer
    auto wire = served.client->StreamSession(recorded);
    if (!wire.ok()) {
      return served.WithLog(wire.status().WithContext("room " + room.metadata.room_id()));
    }
    RoomResult rr;
    if (runtime != nullptr) {
      auto local = categorize::CategorizeSession(*runtime, sent);
      if (!local.ok()) {
        return local.status().WithContext(served.name + ", in process, room " + room.metadata.room_id());
      }
      rr.local = std::move(*local);
    }
    rr.fold = fold_index;
    rr.room = room.metadata.room_id();
    rr.flat = room.metadata.flat_id();
    rr.truth = room.metadata.category();
    rr.label = labels[fold.test[t]];
    rr.wire = std::move(*wire);
    results->push_back(std::move(rr));
    bar.Update(static_cast<double>(t + 1) / fold.test.size());
  }
  bar.Done();
  return Status::Ok();
}


// Prints why the experiment failed; the command's exit code.
int Fail(const Status& s) {
  std::cerr << "roomcat eval: " << s.ToString() << "\n";
  return kExitFailed;
}

// One version of the incremental protocol: what it learned from and how the
// held-out rooms fared.
struct VersionRow {
  std::string what, version;
  int rooms = 0;
  double retrain_s = 0;
  int laser_exemplars = 0, vision_exemplars = 0;
  std::vector<RoomResult> results;
};

int Sum(const google::protobuf::RepeatedField<int32_t>& v) {
  int n = 0;
  for (int x : v) n += x;
  return n;
}

// --incremental B (issue 31 item 5, paper §5.2): per fold, the training flats
// in B seeded batches, uploaded one by one to a fresh roomcatd; the first
// batch retrained from scratch, each next one incrementally (`Retrain` as a
// fleet's operator calls it), then every stored session from scratch. After
// each version the held-out rooms are categorized through `Session`.
int RunIncremental(const Args& args, const std::vector<sim::DatasetRoom>& rooms,
                   const std::vector<int>& labels, const std::vector<std::string>& flats,
                   const std::vector<eval::Fold>& folds, const std::string& config, bool has_images) {
  const CategorySet& categories = CategorySet::Default();
  const int k = categories.size();
  const auto start = Clock::now();
  std::vector<std::pair<int, std::vector<VersionRow>>> per_fold;
  for (std::size_t f = 0; f < folds.size(); ++f) {
    if (args.only_fold > 0 && static_cast<long>(f) + 1 != args.only_fold) continue;
    const eval::Fold& fold = folds[f];
    const std::string name = "fold " + std::to_string(f + 1) + "/" + std::to_string(folds.size());
    // The training flats, shuffled with the fold seed, dealt into B batches.
    std::vector<std::string> train_flats;
    for (int r : fold.train) {
      if (std::find(train_flats.begin(), train_flats.end(), flats[r]) == train_flats.end()) {
        train_flats.push_back(flats[r]);
      }
    }
    if (static_cast<long>(train_flats.size()) < args.incremental) {
      return Fail(InvalidArgumentError(name + ": " + std::to_string(train_flats.size()) +
                                       " training flats cannot make " +
                                       std::to_string(args.incremental) + " batches"));
    }
    std::sort(train_flats.begin(), train_flats.end());
    std::mt19937_64 rng(args.fold_seed * 1000003u + f);
    std::shuffle(train_flats.begin(), train_flats.end(), rng);
    // The first batch is retrained from scratch, which needs every category:
    // for each category it lacks, the first flat (in the shuffled order)
    // that has one moves to the front. Then B consecutive shares.
    std::map<std::string, std::set<int>> categories_of;
    for (int r : fold.train) categories_of[flats[r]].insert(labels[r]);
    std::set<int> wanted, covered;
    for (int r : fold.train) wanted.insert(labels[r]);
    std::vector<std::string> order;
    for (int c : wanted) {
      if (covered.count(c)) continue;
      for (const std::string& flat : train_flats) {
        if (categories_of[flat].count(c) &&
            std::find(order.begin(), order.end(), flat) == order.end()) {
          order.push_back(flat);
          covered.insert(categories_of[flat].begin(), categories_of[flat].end());
          break;
        }
      }
    }
    for (const std::string& flat : train_flats) {
      if (std::find(order.begin(), order.end(), flat) == order.end()) order.push_back(flat);
    }
    std::map<std::string, int> batch_of;
    for (std::size_t i = 0; i < order.size(); ++i) {
      batch_of[order[i]] = static_cast<int>(i * static_cast<std::size_t>(args.incremental) / order.size());
    }

    auto served = Serve(args.roomcatd, config, name);
    if (!served.ok()) return Fail(served.status());
    std::vector<VersionRow> rows;
    int stored = 0;
    const auto retrain = [&](bool from_scratch, const std::string& what) -> Status {
      ProgressBar bar(name + ": " + what);
      v1::RetrainRequest request;
      request.set_from_scratch(from_scratch);
      request.set_activate(true);
      const auto t0 = Clock::now();
      auto done = served->client->Retrain(request, [&](const v1::RetrainProgress& p) {
        bar.Update(p.fraction(), p.stage());
      });
      if (!done.ok()) return served->WithLog(done.status().WithContext(what));
      bar.Done(done->new_version());
      VersionRow row;
      row.what = what;
      row.version = done->new_version();
      row.rooms = stored;
      row.retrain_s = std::chrono::duration<double>(Clock::now() - t0).count();
      auto info = served->client->GetDictionary(row.version);
      if (!info.ok()) return served->WithLog(info.status());
      row.laser_exemplars = Sum(info->laser_exemplars_per_category());
      row.vision_exemplars = Sum(info->vision_exemplars_per_category());
      RC_RETURN_IF_ERROR(StreamTestRooms(*served, rooms, labels, fold, static_cast<int>(f),
                                         args.max_images, nullptr, "categorizing",
                                         &row.results));
      rows.push_back(std::move(row));
      return Status::Ok();
    };
    for (int b = 0; b < args.incremental; ++b) {
      std::vector<int> batch;
      for (int r : fold.train) {
        if (batch_of[flats[r]] == b) batch.push_back(r);
      }
      ProgressBar up(name + ": uploading batch " + std::to_string(b + 1) + " (" +
                     std::to_string(batch.size()) + " rooms)");
      for (std::size_t i = 0; i < batch.size(); ++i) {
        const sim::DatasetRoom& room = rooms[batch[i]];
        // What `roomcat train --max-images-per-room N` would learn from.
        sensor::RoomSession session = TestCopy(room, args.max_images_per_room);
        if (session.session_id.empty()) session.session_id = room.metadata.room_id();
        if (session.robot_id.empty()) session.robot_id = "service-eval";
        v1::RecordedSession recorded = sensor::ToProto(session);
        recorded.mutable_start()->set_category(room.metadata.category());
        auto uploaded = served->client->UploadSession(recorded);
        if (!uploaded.ok()) {
          return Fail(served->WithLog(uploaded.status().WithContext("upload of " + room.metadata.room_id())));
        }
        ++stored;
        up.Update(static_cast<double>(i + 1) / batch.size());
      }
      up.Done();
      const std::string what = b == 0 ? "batch 1, from scratch"
                                      : "+ batch " + std::to_string(b + 1) + ", incremental";
      if (Status s = retrain(b == 0, what); !s.ok()) return Fail(s);
    }
    if (Status s = retrain(true, "batches 1-" + std::to_string(args.incremental) + ", from scratch");
        !s.ok()) {
      return Fail(s);
    }
    per_fold.emplace_back(static_cast<int>(f), std::move(rows));
  }

  // The table: per version, pooled over the folds run (each fold's version i
  // holds the same share of its training flats).
  std::ostringstream md, tsv;
  md << "# Service experiment: incremental retraining through the wire\n\n"
     << "Dataset `" << args.dataset.filename().string() << "` (" << rooms.size() << " rooms), "
     << args.folds.Describe(args.fold_seed)
     << (args.only_fold > 0 ? ", fold " + std::to_string(args.only_fold) + " only" : std::string())
     << "; per fold a fresh roomcatd (config: compute_threads" << (has_images ? ", the vision model files" : "")
     << (args.vision_method.empty() ? std::string()
                                    : ", learning.vision_method " + args.vision_method)
     << "), the training flats in " << args.incremental
     << " seeded batches uploaded with `UploadSession`"
     << (args.max_images_per_room >= 0
             ? " (first " + std::to_string(args.max_images_per_room) + " images of each room)"
             : std::string())
     << ", `Retrain` after each (the first from scratch, then incremental), then one from-scratch "
        "`Retrain` on every stored session; after each version every held-out room streamed "
        "through `Session`"
     << (args.max_images >= 0 ? " (its first " + std::to_string(args.max_images) + " images)"
                              : std::string())
     << ".\n\n"
     << "| version | training rooms | laser Msr | laser Std | vision Msr | fused Msr | fused Acc | "
        "fused Std | laser exemplars | vision exemplars | retrain s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  tsv << "fold\tversion\twhat\ttraining_rooms\tretrain_s\tlaser_exemplars\tvision_exemplars\troom\ttruth\tlaser\tvision\tfused\n";
  const std::size_t versions = per_fold.empty() ? 0 : per_fold.front().second.size();
  for (std::size_t v = 0; v < versions; ++v) {
    std::vector<RoomResult> pooled;
    int rooms_in = 0, laser_ex = 0, vision_ex = 0;
    double retrain_s = 0;
    for (const auto& [f, rows] : per_fold) {
      const VersionRow& row = rows[v];
      pooled.insert(pooled.end(), row.results.begin(), row.results.end());
      rooms_in += row.rooms;
      laser_ex += row.laser_exemplars;
      vision_ex += row.vision_exemplars;
      retrain_s += row.retrain_s;
      for (const RoomResult& r : row.results) {
        const auto cat = [&](const v1::CategoryDistribution& d) {
          const Distribution x = DistributionOf(d, k);
          return x.available ? categories.name(x.Map()) : std::string("-");
        };
        tsv << f << "\t" << row.version << "\t" << row.what << "\t" << row.rooms << "\t"
            << F2(row.retrain_s) << "\t" << row.laser_exemplars << "\t" << row.vision_exemplars
            << "\t" << r.room << "\t" << r.truth << "\t" << cat(r.wire.laser()) << "\t"
            << cat(r.wire.vision()) << "\t" << cat(r.wire.fused()) << "\n";
      }
    }
    const double n = static_cast<double>(per_fold.size());
    auto laser = MeasureOf(pooled, k, [&](const RoomResult& r) { return DistributionOf(r.wire.laser(), k); });
    auto vision = MeasureOf(pooled, k, [&](const RoomResult& r) { return DistributionOf(r.wire.vision(), k); });
    auto fused = MeasureOf(pooled, k, [&](const RoomResult& r) { return DistributionOf(r.wire.fused(), k); });
    if (!laser.ok()) return Fail(laser.status());
    if (!vision.ok()) return Fail(vision.status());
    if (!fused.ok()) return Fail(fused.status());
    md << "| " << per_fold.front().second[v].what << " | " << F2(rooms_in / n) << " | "
       << F2(laser->msr) << " | " << F2(laser->std) << " | " << F2(vision->msr) << " | "
       << F2(fused->msr) << " | " << F2(fused->acc) << " | " << F2(fused->std) << " | "
       << F2(laser_ex / n) << " | " << F2(vision_ex / n) << " | " << F2(retrain_s / n) << " |\n";
  }
  md << "\nRooms, exemplars and retrain time are means per fold; the measures pool every fold's "
        "held-out rooms. In all "
     << F2(std::chrono::duration<double>(Clock::now() - start).count()) << " s (" << args.threads
     << " threads). Per room and version: [incremental.tsv](incremental.tsv).\n";
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (Status s = eval::WriteTextFile(args.out / "report.md", md.str()); !s.ok()) return Fail(s);
  if (Status s = eval::WriteTextFile(args.out / "incremental.tsv", tsv.str()); !s.ok()) return Fail(s);
  std::cout << md.str();
  return kExitOk;
}

}  // namespace

bool IsServiceExperiment(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == "--experiment" && args[i + 1] == "service") return true;
  }
  return false;
}

int RunServiceEval(const std::vector<std::string>& argv) {
  auto parsed = Parse(argv);
  if (!parsed.ok()) {
    std::cerr << "roomcat eval: " << parsed.status().message() << "\n" << kUsage;
    return parsed.status().code() == StatusCode::kNotFound ? kExitFailed : kExitUsage;
  }
  const Args& args = *parsed;
  auto features = ResolveVisionModel(args.vision);
  if (!features.ok()) return Fail(features.status());
  const auto start = Clock::now();

  auto dataset = sim::LoadDataset(args.dataset);
  if (!dataset.ok()) return Fail(dataset.status());
  const CategorySet& categories = CategorySet::Default();
  const int k = categories.size();
  std::vector<sim::DatasetRoom> rooms;
  std::vector<std::string> flats;
  std::vector<int> labels;
  {
    ProgressBar load("loading rooms");
    for (std::size_t i = 0; i < dataset->room_dirs.size(); ++i) {
      auto room = sim::LoadRoom(dataset->room_dirs[i]);
      if (!room.ok()) return Fail(room.status());
      auto c = categories.Find(room->metadata.category());
      if (!c.ok()) return Fail(c.status().WithContext("room " + room->metadata.room_id()));
      labels.push_back(*c);
      flats.push_back(room->metadata.flat_id());
      rooms.push_back(std::move(*room));
      load.Update(static_cast<double>(i + 1) / dataset->room_dirs.size());
    }
    load.Done(std::to_string(rooms.size()) + " rooms");
  }
  int images = 0;
  for (const auto& r : rooms) images += static_cast<int>(r.session.images.size());
  if (images == 0) {
    std::cout << "the dataset has no images: laser only (the vision and fused columns are "
                 "the laser's)\n";
  }
  auto groups = eval::GroupsOf(flats, labels, args.folds, args.fold_seed);
  if (!groups.ok()) return Fail(groups.status());
  auto folds = eval::MakeFolds(*groups);
  if (!folds.ok()) return Fail(folds.status());

  categorize::TrainerOptions trainer;  // what `roomcat train` uses, flag for flag
  trainer.runtime.features = *features;
  if (args.max_images_per_room >= 0) {
    trainer.max_images_per_room = static_cast<int>(args.max_images_per_room);
  }
  std::string config = "compute_threads: " + std::to_string(args.threads) + "\n";
  if (!args.vision_method.empty()) {
    trainer.vision_method = *categorize::ParseDictionaryMethod(args.vision_method);
    config += "learning { vision_method: \"" + args.vision_method + "\" }\n";
  }
  if (!features->dnn.model_path.empty()) {
    config += "vision { model_path: " + QuotedText(features->dnn.model_path);
    if (!features->dnn.config_path.empty()) {
      config += " model_config_path: " + QuotedText(features->dnn.config_path);
    }
    // What a from-scratch Retrain on a fresh store describes images with
    // (--incremental); a served dictionary's own feature_config wins.
    v1::VisionFeatureConfig prepared;
    categorize::FeatureConfigToProto(features->dnn, &prepared);
    prepared.clear_model_file();
    prepared.clear_config_file();
    std::string text;
    google::protobuf::TextFormat::Printer printer;
    printer.SetSingleLineMode(true);
    printer.PrintToString(prepared, &text);
    config += " feature_config { " + text + "}";
    config += " }\n";
  }
  ThreadPool pool({.num_threads = static_cast<int>(args.threads)});
  if (args.incremental > 0) {
    return RunIncremental(args, rooms, labels, flats, *folds, config, images > 0);
  }
  std::vector<RoomResult> results;
  std::vector<std::string> fold_notes;
  double train_s = 0, stream_s = 0;
  for (std::size_t f = 0; f < folds->size(); ++f) {
    if (args.only_fold > 0 && static_cast<long>(f) + 1 != args.only_fold) continue;
    const eval::Fold& fold = (*folds)[f];
    const std::string name = "fold " + std::to_string(f + 1) + "/" + std::to_string(folds->size());
    std::vector<categorize::TrainingRoom> training;
    for (int r : fold.train) training.push_back({&rooms[r].session, labels[r]});
    ProgressBar bar(name + ": training on " + std::to_string(training.size()) + " rooms");
    const auto t0 = Clock::now();
    categorize::TrainingReport report;
    auto model = categorize::TrainModel(
        training, categories, trainer, &pool,
        [&](std::string_view stage, double x) { bar.Update(x, stage); }, &report);
    if (!model.ok()) return Fail(model.status().WithContext(name));
    bar.Done();
    train_s += std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string bytes = proto::SerializeDeterministic(categorize::ModelToProto(*model));

    auto served = Serve(args.roomcatd, config, name);
    if (!served.ok()) return Fail(served.status());
    auto info = served->client->ImportDictionary(bytes, {});
    if (!info.ok()) return Fail(served->WithLog(info.status()));
    auto active = served->client->ActivateDictionary(info->version());
    if (!active.ok()) return Fail(served->WithLog(active.status()));
    auto shown = served->client->GetDictionary(info->version());
    if (shown.ok()) fold_notes.push_back(name + ": served as " + shown->parameters().served());

    // In process: the same dictionary, the runtime options `roomcatd` would use.
    auto shared = std::make_shared<const categorize::RoomModel>(std::move(*model));
    categorize::RuntimeOptions local_options = trainer.runtime;
    auto runtime = categorize::ModelRuntime::Create(shared, local_options, &pool);
    if (!runtime.ok()) return Fail(runtime.status().WithContext(name + ", in process"));

    const auto t1 = Clock::now();
    if (Status s = StreamTestRooms(*served, rooms, labels, fold, static_cast<int>(f),
                                   args.max_images, runtime->get(), "streaming", &results);
        !s.ok()) {
      return Fail(s);
    }
    stream_s += std::chrono::duration<double>(Clock::now() - t1).count();
  }

  // Measures: per modality, through the wire and in process.
  struct Column {
    std::string name;
    std::function<Distribution(const RoomResult&)> of;
  };
  const std::vector<Column> columns = {
      {"laser, through the wire", [&](const RoomResult& r) { return DistributionOf(r.wire.laser(), k); }},
      {"vision, through the wire", [&](const RoomResult& r) { return DistributionOf(r.wire.vision(), k); }},
      {"fused, through the wire", [&](const RoomResult& r) { return DistributionOf(r.wire.fused(), k); }},
      {"laser, in process", [](const RoomResult& r) { return r.local.laser; }},
      {"vision, in process", [](const RoomResult& r) { return r.local.vision; }},
      {"fused, in process", [](const RoomResult& r) { return r.local.fused; }},
  };
  std::ostringstream md;
  md << "# Service experiment: accuracy through the wire\n\n"
     << "Dataset `" << args.dataset.filename().string() << "` (" << rooms.size() << " rooms, "
     << images << " images), " << args.folds.Describe(args.fold_seed)
     << "; vision features " << (features->dnn.model_path.empty() ? "builtin" : args.vision.model)
     << "; every dictionary trained as `roomcat train` trains it (defaults, vision dictionary "
     << categorize::DictionaryMethodName(trainer.vision_method)
     << (args.max_images_per_room >= 0
             ? ", --max-images-per-room " + std::to_string(args.max_images_per_room)
             : std::string())
     << "), served by a fresh roomcatd per fold with no config but compute_threads"
     << (features->dnn.model_path.empty() ? "" : " and the vision model files")
     << "; every test room streamed whole through `Session`, "
     << (args.max_images >= 0 ? "its first " + std::to_string(args.max_images) + " images"
                              : std::string("all its images"))
     << ".\n\n"
     << "| answer | Msr | Acc | Std |";
  for (int c = 0; c < k; ++c) md << " " << categories.abbrev(c) << " |";
  md << "\n|---|---|---|---|";
  for (int c = 0; c < k; ++c) md << "---|";
  md << "\n";
  for (const Column& col : columns) {
    eval::ConfusionMatrix m(k);
    for (const RoomResult& r : results) {
      if (Status s = m.Add(r.label, MapOf(col.of(r))); !s.ok()) return Fail(s);
    }
    auto ms = eval::ComputeMeasures(m);
    if (!ms.ok()) return Fail(ms.status());
    md << "| " << col.name << " | " << F2(ms->msr) << " | " << F2(ms->acc) << " | " << F2(ms->std)
       << " |";
    for (int c = 0; c < k; ++c) md << " " << F2(m.Percent(c, c)) << " |";
    md << "\n";
  }
  int disagree = 0;
  double max_gap = 0;
  for (const RoomResult& r : results) {
    const Distribution w = DistributionOf(r.wire.fused(), k);
    if (MapOf(w) != MapOf(r.local.fused)) ++disagree;
    if (w.available && r.local.fused.available) {
      for (int c = 0; c < k; ++c) max_gap = std::max(max_gap, std::abs(w.p[c] - r.local.fused.p[c]));
    }
  }
  md << "\nThrough the wire against in process (the same dictionary): " << disagree << " of "
     << results.size() << " rooms get another fused answer; the largest difference of a fused "
     << "probability is " << std::setprecision(3) << max_gap << ".\n\n";
  for (const auto& n : fold_notes) md << "- " << n << "\n";
  md << "\nTraining " << F2(train_s) << " s, streaming " << F2(stream_s) << " s, in all "
     << F2(std::chrono::duration<double>(Clock::now() - start).count()) << " s ("
     << args.threads << " threads).\n\nPer room: [predictions.tsv](predictions.tsv).\n";

  std::ostringstream tsv;
  tsv << "room\tflat\tfold\ttruth\tlaser\tvision\tfused\tfused_in_process\tlaser_weight\tlmvgs\timages";
  for (int c = 0; c < k; ++c) tsv << "\tfused_p_" << categories.abbrev(c);
  tsv << "\n";
  for (const RoomResult& r : results) {
    const auto name = [&](const Distribution& d) {
      return d.available ? categories.name(d.Map()) : std::string("-");
    };
    const Distribution fused = DistributionOf(r.wire.fused(), k);
    tsv << r.room << "\t" << r.flat << "\t" << r.fold << "\t" << r.truth << "\t"
        << name(DistributionOf(r.wire.laser(), k)) << "\t" << name(DistributionOf(r.wire.vision(), k)) << "\t"
        << name(fused) << "\t" << name(r.local.fused) << "\t" << r.wire.laser_weight() << "\t"
        << r.wire.lmvgs() << "\t" << r.wire.images();
    for (int c = 0; c < k; ++c) tsv << "\t" << (fused.available ? fused.p[c] : 0.0);
    tsv << "\n";
  }
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (Status s = eval::WriteTextFile(args.out / "report.md", md.str()); !s.ok()) return Fail(s);
  if (Status s = eval::WriteTextFile(args.out / "predictions.tsv", tsv.str()); !s.ok()) return Fail(s);
  std::cout << md.str();
  return kExitOk;
}

}  // namespace roomcat::client
