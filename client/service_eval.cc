#include "client/service_eval.h"

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "client/parse_number.h"
#include "client/progress.h"
#include "client/roomcat_client.h"
#include "client/server_commands.h"
#include "client/vision_model.h"
#include "core/categorize/model.h"
#include "core/categorize/trainer.h"
#include "core/common/categories.h"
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
    "                    [--roomcatd PATH]\n"
    "  Per fold (default 5 folds by flat): trains a dictionary as `roomcat train`\n"
    "  does, starts a roomcatd on loopback with a fresh store (--roomcatd, default\n"
    "  the one built beside this roomcat, or $ROOMCATD), imports and activates\n"
    "  it, and streams every test room through the Session RPC (its first M\n"
    "  images with --max-images, else all; --max-images-per-room N: what\n"
    "  training uses, as roomcat train's flag). Writes\n"
    "  report.md (Msr / Acc / Std of laser, vision and fused, through the wire\n"
    "  and in process) and predictions.tsv to --out.\n";

struct Args {
  fs::path dataset, out, roomcatd;
  eval::FoldPlan folds;
  uint64_t fold_seed = 1;
  VisionModelArgs vision;
  long max_images_per_room = -1;
  long max_images = -1;  // images streamed per test room (-1: all)
  long threads = 2;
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
      if (!out) return Status(StatusCode::kInternal, "cannot write " + conf.string());
    }
    int out_pipe[2];
    if (pipe(out_pipe) != 0) return Status(StatusCode::kInternal, "pipe failed");
    const std::string db = (dir / "roomcat.db").string();
    const pid_t pid = fork();
    if (pid < 0) return Status(StatusCode::kInternal, "fork failed");
    if (pid == 0) {
      dup2(out_pipe[1], STDOUT_FILENO);
      const int log = open(s->log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) dup2(log, STDERR_FILENO);
      close(out_pipe[0]);
      close(out_pipe[1]);
      const std::string bin = binary.string(), c = conf.string();
      execl(bin.c_str(), bin.c_str(), "--config", c.c_str(), "--listen", "127.0.0.1:0", "--db",
            db.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(out_pipe[1]);
    s->pid_ = pid;
    // The first line: "roomcatd listening on HOST:PORT", within 60 s.
    FILE* in = fdopen(out_pipe[0], "r");
    s->stdout_ = in;
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    std::string line;
    while (Clock::now() < deadline) {
      int ch = std::fgetc(in);
      if (ch == EOF) break;
      if (ch != '\n') {
        line.push_back(static_cast<char>(ch));
        continue;
      }
      const std::string prefix = "roomcatd listening on ";
      if (line.rfind(prefix, 0) == 0) {
        s->address_ = line.substr(prefix.size());
        return s;
      }
      line.clear();
    }
    return Status(StatusCode::kUnavailable,
                  "roomcatd did not start (" + binary.string() + "): " + s->LastLog());
  }

  ~LoopbackServer() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      const auto deadline = Clock::now() + std::chrono::seconds(20);
      while (waitpid(pid_, &status, WNOHANG) == 0) {
        if (Clock::now() > deadline) {
          kill(pid_, SIGKILL);
          waitpid(pid_, &status, 0);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    if (stdout_ != nullptr) std::fclose(stdout_);
  }

  const std::string& address() const { return address_; }
  bool Alive() const { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }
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
  pid_t pid_ = -1;
  FILE* stdout_ = nullptr;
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
  auto fail = [](const Status& s) {
    std::cerr << "roomcat eval: " << s.ToString() << "\n";
    return kExitFailed;
  };
  auto features = ResolveVisionModel(args.vision);
  if (!features.ok()) return fail(features.status());
  const auto start = Clock::now();

  auto dataset = sim::LoadDataset(args.dataset);
  if (!dataset.ok()) return fail(dataset.status());
  const CategorySet& categories = CategorySet::Default();
  const int k = categories.size();
  std::vector<sim::DatasetRoom> rooms;
  std::vector<std::string> flats;
  std::vector<int> labels;
  {
    ProgressBar load("loading rooms");
    for (std::size_t i = 0; i < dataset->room_dirs.size(); ++i) {
      auto room = sim::LoadRoom(dataset->room_dirs[i]);
      if (!room.ok()) return fail(room.status());
      auto c = categories.Find(room->metadata.category());
      if (!c.ok()) return fail(c.status().WithContext("room " + room->metadata.room_id()));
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
  if (!groups.ok()) return fail(groups.status());
  auto folds = eval::MakeFolds(*groups);
  if (!folds.ok()) return fail(folds.status());

  categorize::TrainerOptions trainer;  // what `roomcat train` uses, flag for flag
  trainer.runtime.features = *features;
  if (args.max_images_per_room >= 0) {
    trainer.max_images_per_room = static_cast<int>(args.max_images_per_room);
  }
  std::string config = "compute_threads: " + std::to_string(args.threads) + "\n";
  if (!features->dnn.model_path.empty()) {
    config += "vision { model_path: " + QuotedText(features->dnn.model_path);
    if (!features->dnn.config_path.empty()) {
      config += " model_config_path: " + QuotedText(features->dnn.config_path);
    }
    config += " }\n";
  }
  ThreadPool pool({.num_threads = static_cast<int>(args.threads)});
  std::vector<RoomResult> results;
  std::vector<std::string> fold_notes;
  double train_s = 0, stream_s = 0;
  for (std::size_t f = 0; f < folds->size(); ++f) {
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
    if (!model.ok()) return fail(model.status().WithContext(name));
    bar.Done();
    train_s += std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string bytes = proto::SerializeDeterministic(categorize::ModelToProto(*model));

    auto scratch = ScratchDir::Create();
    if (!scratch.ok()) return fail(scratch.status());
    auto server = LoopbackServer::Start(args.roomcatd, scratch->path(), config);
    if (!server.ok()) return fail(server.status().WithContext(name));
    ClientOptions co;
    co.address = (*server)->address();
    co.deadline_s = 1800;  // a room's work, not a network round trip
    auto client = RoomcatClient::Connect(co);
    if (!client.ok()) return fail(client.status().WithContext(name));
    const auto with_log = [&](const Status& s) {
      return Status(s.code(), name + ": " + s.message() + "\n" + (*server)->LastLog());
    };
    auto info = (*client)->ImportDictionary(bytes, {});
    if (!info.ok()) return fail(with_log(info.status()));
    auto active = (*client)->ActivateDictionary(info->version());
    if (!active.ok()) return fail(with_log(active.status()));
    auto shown = (*client)->GetDictionary(info->version());
    if (shown.ok()) fold_notes.push_back(name + ": served as " + shown->parameters().served());

    // In process: the same dictionary, the runtime options `roomcatd` would use.
    auto shared = std::make_shared<const categorize::RoomModel>(std::move(*model));
    categorize::RuntimeOptions local_options = trainer.runtime;
    auto runtime = categorize::ModelRuntime::Create(shared, local_options, &pool);
    if (!runtime.ok()) return fail(runtime.status().WithContext(name + ", in process"));

    ProgressBar sbar(name + ": streaming " + std::to_string(fold.test.size()) + " rooms");
    const auto t1 = Clock::now();
    for (std::size_t t = 0; t < fold.test.size(); ++t) {
      const sim::DatasetRoom& room = rooms[fold.test[t]];
      // The streamed copy keeps its first M images (as categorize
      // --max-images); the room itself stays whole for the other folds'
      // training.
      sensor::RoomSession sent = room.session;
      if (args.max_images >= 0 && static_cast<long>(sent.images.size()) > args.max_images) {
        sent.images.resize(static_cast<std::size_t>(args.max_images));
      }
      v1::RecordedSession recorded = sensor::ToProto(sent);
      recorded.mutable_start()->clear_category();  // the server must not see the answer
      auto wire = (*client)->StreamSession(recorded);
      if (!wire.ok()) {
        return fail(with_log(wire.status().WithContext("room " + room.metadata.room_id() +
                                                       ((*server)->Alive() ? "" : " (roomcatd died)"))));
      }
      auto local = categorize::CategorizeSession(**runtime, sent);
      if (!local.ok()) return fail(local.status().WithContext(name + ", room " + room.metadata.room_id()));
      RoomResult rr;
      rr.fold = static_cast<int>(f);
      rr.room = room.metadata.room_id();
      rr.flat = room.metadata.flat_id();
      rr.truth = room.metadata.category();
      rr.label = labels[fold.test[t]];
      rr.wire = std::move(*wire);
      rr.local = std::move(*local);
      results.push_back(std::move(rr));
      sbar.Update(static_cast<double>(t + 1) / fold.test.size());
    }
    sbar.Done();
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
     << "; every dictionary trained as `roomcat train` trains it (defaults"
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
      if (Status s = m.Add(r.label, MapOf(col.of(r))); !s.ok()) return fail(s);
    }
    auto ms = eval::ComputeMeasures(m);
    if (!ms.ok()) return fail(ms.status());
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
  if (Status s = eval::WriteTextFile(args.out / "report.md", md.str()); !s.ok()) return fail(s);
  if (Status s = eval::WriteTextFile(args.out / "predictions.tsv", tsv.str()); !s.ok()) return fail(s);
  std::cout << md.str();
  return kExitOk;
}

}  // namespace roomcat::client
