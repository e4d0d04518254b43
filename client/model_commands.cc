#include "client/model_commands.h"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "client/parse_number.h"
#include "client/progress.h"
#include "client/server_commands.h"
#include "client/vision_model.h"
#include "core/categorize/trainer.h"
#include "core/sensor/sensor_proto.h"
#include "core/sim/dataset.h"
#include "proto/deterministic.h"

namespace roomcat::client {
namespace {

constexpr char kTrainUsage[] =
    "usage: roomcat train --dataset DIR --out FILE [--laser-method mcabe|greedy|ap]\n"
    "                     [--vision-method greedy|mcabe|ap] [--method M] [--test-every K] [--max-images-per-room N] [--threads T]\n"
    "                     [--laser-balance-std-penalty L] [--laser-weight W]\n"
    "                     [--vision-model builtin|yolo|FILE [--vision-config F]\n"
    "                      [--vision-layer NAME] [--vision-input-size N]]\n"
    "  Learns a dictionary (laser vocabulary, LMVG and vision exemplars, the\n"
    "  temperatures, the laser recall balance and the fusion of eq. (9)) from the\n"
    "  dataset's rooms and writes it (roomcat.v1.Dictionary) to FILE, ready for\n"
    "  `roomcat dict import`. --test-every K holds out every K-th flat (default 0:\n"
    "  train on all rooms); `roomcat categorize --dataset DIR --test-every K` then\n"
    "  categorizes exactly the held-out rooms.\n"
    "  --laser-method (default mcabe) and --vision-method (default greedy: every\n"
    "  training part an exemplar, up to 40000) choose each modality's dictionary;\n"
    "  --method M sets both (flags apply in order); --vision-method mcabe is the\n"
    "  paper's. A server's incremental Retrain of a dictionary learned with\n"
    "  another method needs one from-scratch Retrain (docs/spec.md 9.1).\n"
    "  --laser-balance-std-penalty L: the laser recall balance maximizes the\n"
    "  training rooms' Msr - L * Std (default 2, the E configuration; 0 = Msr).\n"
    "  --laser-weight W: fix the fusion weight w of eq. (9) at W in [0, 1] for\n"
    "  every laser rule (0.88 is the paper's); by default w is learned per rule\n"
    "  on the training rooms, with the fused answers' recall balance\n"
    "  (docs/spec.md 10.1).\n"
    "  --vision-model: the feature extractor of the vision parts (default\n"
    "  builtin; yolo = yolo-fastest-1.1 of $ROOMCAT_SHARED_DATA/models, default\n"
    "  ../shared/data beside the checkout; or a weights file read by OpenCV dnn).\n"
    "  The dictionary records it; roomcatd serving it needs the same model file\n"
    "  in vision { model_path model_config_path }.\n";

constexpr char kCategorizeUsage[] =
    "usage: roomcat categorize [--oneshot] [--max-images N] ROOM_DIR...\n"
    "       roomcat categorize [--oneshot] [--max-images N] --dataset DIR --test-every K\n"
    "  Streams each room (scans, odometry, images) through roomcatd's Session RPC\n"
    "  (--oneshot: the Categorize RPC) and prints the laser, vision and fused\n"
    "  distributions; with several labelled rooms, the accuracy.\n";

// Every K-th flat (sorted by id) is held out; K = 0 holds out nothing.
// Splitting by flat keeps correlated rooms of one flat on one side.
std::pair<std::vector<std::filesystem::path>, std::vector<std::filesystem::path>> SplitByFlat(
    const sim::Dataset& dataset, long test_every) {
  std::set<std::string> flats;
  for (const auto& r : dataset.manifest.rooms()) flats.insert(r.flat_id());
  std::set<std::string> test_flats;
  long i = 0;
  for (const auto& f : flats) {
    if (test_every > 0 && i % test_every == 0) test_flats.insert(f);
    ++i;
  }
  std::vector<std::filesystem::path> train, test;
  for (int r = 0; r < dataset.manifest.rooms_size(); ++r) {
    (test_flats.count(dataset.manifest.rooms(r).flat_id()) ? test : train)
        .push_back(dataset.room_dirs[r]);
  }
  return {train, test};
}

int Fail(const Status& s) {
  std::cerr << "roomcat: " << s.ToString() << "\n";
  return ExitCodeFor(s);
}

std::string Row(const v1::CategoryDistribution& d) {
  if (!d.available()) return "(no data)";
  std::ostringstream out;
  out << std::setw(12) << std::left << d.map_category();
  for (const auto& p : d.probabilities()) out << " " << std::fixed << std::setprecision(2) << p.probability();
  return out.str();
}

// What training learned about fusing the two modalities, one line per rule.
std::string FusionSummary(const categorize::RoomModel& model) {
  std::ostringstream out;
  const CategorySet& categories = model.categories;
  if (model.fusion.empty()) {
    out << "fusion: laser weight " << model.laser_weight << ", vision weight "
        << 1 - model.laser_weight << " (eq. 9; nothing learned"
        << (model.has_laser() && model.has_vision() ? "" : ": the model lacks a modality") << ")\n";
    return out.str();
  }
  out << "fusion (eq. 9) learned per laser rule on " << model.fusion.front().rooms
      << " training rooms:\n";
  for (const categorize::FusionCalibration& f : model.fusion) {
    out << "  " << categorize::LaserVoteName(f.vote) << " vote, tau "
        << (f.temperature ? "on " : "off") << ", laser balance " << (f.laser_balance ? "on " : "off")
        << ": w " << std::fixed << std::setprecision(2) << f.laser_weight
        << (f.weight_fitted ? " (learned)" : " (fixed)") << ", fused balance";
    if (f.fused_balance.empty()) {
      out << " none";
    } else {
      for (int c = 0; c < categories.size(); ++c) {
        out << (c ? ", " : " ") << categories.abbrev(c) << " " << std::setprecision(3)
            << f.fused_balance[c];
      }
    }
    out << std::defaultfloat << "\n";
  }
  return out.str();
}

}  // namespace

int RunTrain(const std::vector<std::string>& args) {
  std::string dataset_dir, out_path;
  const categorize::TrainerOptions defaults;
  std::string laser_method = categorize::DictionaryMethodName(defaults.laser_method);
  std::string vision_method = categorize::DictionaryMethodName(defaults.vision_method);
  long test_every = 0, max_images = -1, threads = 0;
  std::optional<double> std_penalty;
  std::optional<double> laser_weight;
  VisionModelArgs vision_model;
  for (std::size_t i = 0; i < args.size(); ++i) {
    auto next = [&](std::string* v) {
      if (i + 1 >= args.size()) return false;
      *v = args[++i];
      return true;
    };
    std::string v;
    if (auto vm = ParseVisionModelFlag(args, &i, &vision_model); !vm.ok()) {
      std::cerr << "roomcat train: " << vm.status().message() << "\n";
      return kExitUsage;
    } else if (*vm) {
      continue;
    }
    if (args[i] == "--dataset" && next(&dataset_dir)) continue;
    if (args[i] == "--out" && next(&out_path)) continue;
    if (args[i] == "--method" && next(&laser_method)) {
      vision_method = laser_method;
      continue;
    }
    if (args[i] == "--laser-method" && next(&laser_method)) continue;
    if (args[i] == "--vision-method" && next(&vision_method)) continue;
    if (args[i] == "--test-every" && next(&v) && ParseNumber(v, &test_every) && test_every >= 0) continue;
    if (args[i] == "--max-images-per-room" && next(&v) && ParseNumber(v, &max_images) && max_images >= 0) continue;
    if (args[i] == "--threads" && next(&v) && ParseNumber(v, &threads) && threads >= 0) continue;
    if (args[i] == "--laser-balance-std-penalty" && next(&v)) {
      double l = 0;
      if (!ParseNumber(v, &l)) {
        std::cerr << "roomcat train: --laser-balance-std-penalty " << v << ": not a number\n";
        return kExitUsage;
      }
      std_penalty = l;
      continue;
    }
    if (args[i] == "--laser-weight" && next(&v)) {
      double w = 0;
      if (!ParseNumber(v, &w) || !(w >= 0 && w <= 1)) {
        std::cerr << "roomcat train: --laser-weight " << v
                  << ": the fusion weight must be a number in [0, 1]\n";
        return kExitUsage;
      }
      laser_weight = w;
      continue;
    }
    std::cerr << "roomcat train: bad argument '" << args[i] << "'\n" << kTrainUsage;
    return kExitUsage;
  }
  if (dataset_dir.empty() || out_path.empty()) {
    std::cerr << kTrainUsage;
    return kExitUsage;
  }
  categorize::TrainerOptions options;
  for (auto [flag, name, method] :
       {std::tuple{"--laser-method", &laser_method, &options.laser_method},
        std::tuple{"--vision-method", &vision_method, &options.vision_method}}) {
    auto parsed = categorize::ParseDictionaryMethod(*name);
    if (!parsed.ok()) {
      std::cerr << "roomcat train: " << flag << " " << *name << ": " << parsed.status().message()
                << "\n";
      return kExitUsage;
    }
    *method = *parsed;
  }
  if (max_images >= 0) options.max_images_per_room = static_cast<int>(max_images);
  if (std_penalty) options.laser_balance_std_penalty = *std_penalty;
  if (laser_weight) {
    options.learn_laser_weight = false;
    options.laser_weight = *laser_weight;
  }
  auto features = ResolveVisionModel(vision_model);
  if (!features.ok()) {
    std::cerr << "roomcat train: " << features.status().message() << "\n";
    return features.status().code() == StatusCode::kNotFound ? kExitFailed : kExitUsage;
  }
  options.runtime.features = *features;
  if (Status s = options.Validate(); !s.ok()) {
    std::cerr << "roomcat train: --laser-balance-std-penalty: " << s.message() << "\n";
    return kExitUsage;
  }

  auto dataset = sim::LoadDataset(dataset_dir);
  if (!dataset.ok()) return Fail(dataset.status());
  auto [train_dirs, test_dirs] = SplitByFlat(*dataset, test_every);
  if (train_dirs.empty()) return Fail(InvalidArgumentError("no training rooms left"));

  const CategorySet& categories = CategorySet::Default();
  std::vector<sim::DatasetRoom> rooms;
  ProgressBar load("loading rooms");
  for (std::size_t i = 0; i < train_dirs.size(); ++i) {
    auto room = sim::LoadRoom(train_dirs[i]);
    if (!room.ok()) return Fail(room.status());
    rooms.push_back(std::move(*room));
    load.Update(static_cast<double>(i + 1) / train_dirs.size(),
                std::to_string(i + 1) + "/" + std::to_string(train_dirs.size()));
  }
  load.Done(std::to_string(rooms.size()) + " training rooms (" +
            std::to_string(test_dirs.size()) + " held out)");
  std::vector<categorize::TrainingRoom> training;
  for (const auto& r : rooms) {
    auto c = categories.Find(r.metadata.category());
    if (!c.ok()) return Fail(c.status().WithContext("room " + r.metadata.room_id()));
    training.push_back({&r.session, *c});
  }
  ThreadPool pool({.num_threads = static_cast<int>(threads)});
  ProgressBar bar("training (laser " + laser_method + ", vision " + vision_method + ")");
  categorize::TrainingReport report;
  auto model = categorize::TrainModel(
      training, categories, options, &pool,
      [&](std::string_view stage, double f) { bar.Update(f, stage); }, &report);
  if (!model.ok()) return Fail(model.status());
  bar.Done();
  const std::string bytes = proto::SerializeDeterministic(categorize::ModelToProto(*model));
  {
    std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) return Fail(Status(StatusCode::kInternal, "cannot write " + out_path));
  }
  std::cout << "trained on " << report.rooms << " rooms: " << report.lmvgs << " LMVGs -> "
            << report.laser_exemplars << " laser exemplars (temperature "
            << report.laser_temperature_mean << " mean vote, " << report.laser_temperature_best
            << " best vote); " << report.vision_parts
            << " parts of " << report.images << " images -> " << report.vision_exemplars
            << " vision exemplars (temperature " << report.temperature << ")\n";
  std::cout << "vision features: " << (model->feature_extractor.empty() ? "none" : model->feature_extractor)
            << "\n";
  if (const std::vector<double>* b =
          model->laser_balance_for(categorize::LaserVote::kMean, /*temperature=*/false)) {
    std::ostringstream line;
    line << std::fixed << std::setprecision(3) << "laser recall balance (laser.balance), mean vote:";
    for (int c = 0; c < categories.size(); ++c) {
      line << (c ? ", " : " ") << categories.abbrev(c) << " " << (*b)[c];
    }
    line << " (Msr - " << std::defaultfloat << options.laser_balance_std_penalty << " * Std)";
    std::cout << line.str() << "\n";
  }
  std::cout << FusionSummary(*model);
  std::cout << "wrote " << out_path << " (" << bytes.size() << " bytes)\n";
  return kExitOk;
}

int RunCategorize(const ClientOptions& options, const std::vector<std::string>& args) {
  bool oneshot = false;
  long test_every = -1, max_images = -1;
  std::string dataset_dir;
  std::vector<std::filesystem::path> room_dirs;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string v;
    auto next = [&](std::string* out) {
      if (i + 1 >= args.size()) return false;
      *out = args[++i];
      return true;
    };
    if (args[i] == "--oneshot") {
      oneshot = true;
    } else if (args[i] == "--dataset" && next(&dataset_dir)) {
    } else if (args[i] == "--test-every" && next(&v) && ParseNumber(v, &test_every) && test_every > 0) {
    } else if (args[i] == "--max-images" && next(&v) && ParseNumber(v, &max_images) && max_images >= 0) {
    } else if (!args[i].empty() && args[i][0] != '-') {
      room_dirs.push_back(args[i]);
    } else {
      std::cerr << "roomcat categorize: bad argument '" << args[i] << "'\n" << kCategorizeUsage;
      return kExitUsage;
    }
  }
  if (!dataset_dir.empty()) {
    if (test_every <= 0 || !room_dirs.empty()) {
      std::cerr << kCategorizeUsage;
      return kExitUsage;
    }
    auto dataset = sim::LoadDataset(dataset_dir);
    if (!dataset.ok()) return Fail(dataset.status());
    room_dirs = SplitByFlat(*dataset, test_every).second;
  }
  if (room_dirs.empty()) {
    std::cerr << kCategorizeUsage;
    return kExitUsage;
  }
  auto client = RoomcatClient::Connect(options);
  if (!client.ok()) {
    std::cerr << "roomcat: " << client.status().message() << "\n";
    return kExitUsage;
  }
  const CategorySet& categories = CategorySet::Default();
  int labelled = 0, correct = 0;
  std::map<std::pair<std::string, std::string>, int> confusion;
  std::cout << std::left << std::setw(34) << "ROOM" << std::setw(12) << "TRUTH" << std::setw(12)
            << "FUSED" << "  laser | vision  (probabilities in order";
  for (const auto& c : categories.categories()) std::cout << " " << c.abbrev;
  std::cout << ")\n";
  for (std::size_t r = 0; r < room_dirs.size(); ++r) {
    auto room = sim::LoadRoom(room_dirs[r]);
    if (!room.ok()) return Fail(room.status());
    if (max_images >= 0 && static_cast<long>(room->session.images.size()) > max_images) {
      room->session.images.resize(static_cast<std::size_t>(max_images));
    }
    v1::RecordedSession recorded = sensor::ToProto(room->session);
    recorded.mutable_start()->clear_category();  // the server must not see the answer
    ProgressBar bar("room " + std::to_string(r + 1) + "/" + std::to_string(room_dirs.size()) +
                    " " + room->metadata.room_id());
    Result<v1::Categorization> answer =
        oneshot ? (*client)->Categorize(recorded)
                : (*client)->StreamSession(
                      recorded,
                      [&](const v1::SessionUpdate& u) {
                        if (u.has_progress()) {
                          for (const std::string& w : u.progress().warnings()) {
                            std::cerr << "roomcat: warning: room " << room->metadata.room_id()
                                      << ": " << w << "\n";
                          }
                          bar.Update(0.99, "fused so far: " + u.progress().fused().map_category());
                        }
                      },
                      [&](int done, int total) {
                        bar.Update(0.95 * done / total, "streaming");
                      });
    bar.Done();
    if (!answer.ok()) return Fail(answer.status().WithContext("room " + room->metadata.room_id()));
    const std::string truth = room->metadata.category();
    const std::string guess = answer->fused().map_category();
    if (!truth.empty()) {
      ++labelled;
      if (truth == guess) ++correct;
      ++confusion[{truth, guess}];
    }
    std::cout << std::left << std::setw(34) << room->metadata.room_id() << std::setw(12) << truth
              << std::setw(12) << guess << "  " << Row(answer->laser()) << " | "
              << Row(answer->vision()) << "   (" << answer->lmvgs() << " LMVGs, "
              << answer->images() << " images, dictionary " << answer->dictionary_version()
              << ")\n";
    // A modality with no answer says why (issue 25): never an empty answer alone.
    for (const auto& [name, d] : {std::pair{"laser", &answer->laser()},
                                  std::pair{"vision", &answer->vision()},
                                  std::pair{"fused", &answer->fused()}}) {
      if (d->available()) continue;
      std::cout << "    " << name << ": no answer: "
                << (d->reason().empty() ? "(the server gave no reason)" : d->reason()) << "\n";
    }
  }
  if (labelled > 1) {
    std::cout << "\naccuracy: " << correct << "/" << labelled << " = " << std::fixed
              << std::setprecision(1) << 100.0 * correct / labelled << " %\n";
    std::cout << "confusion (rows truth, columns fused answer):\n" << std::setw(14) << "";
    for (const auto& c : categories.categories()) std::cout << std::setw(5) << c.abbrev;
    std::cout << "\n";
    for (const auto& t : categories.categories()) {
      std::cout << std::setw(14) << t.name;
      for (const auto& g : categories.categories()) {
        std::cout << std::setw(5) << confusion[{t.name, g.name}];
      }
      std::cout << "\n";
    }
  }
  return kExitOk;
}

int RunUpload(const ClientOptions& options, const std::vector<std::string>& args) {
  constexpr char kUsage[] =
      "usage: roomcat upload ROOM_DIR...\n"
      "       roomcat upload --dataset DIR [--test-every K]   (the training rooms)\n"
      "  Sends labelled rooms (scans, odometry, images, category) to roomcatd's\n"
      "  training store, for `roomcat retrain`.\n";
  std::string dataset_dir;
  long test_every = 0;
  std::vector<std::filesystem::path> room_dirs;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--dataset" && i + 1 < args.size()) {
      dataset_dir = args[++i];
    } else if (args[i] == "--test-every" && i + 1 < args.size() && ParseNumber(args[i + 1], &test_every) &&
               test_every >= 0) {
      ++i;
    } else if (!args[i].empty() && args[i][0] != '-') {
      room_dirs.push_back(args[i]);
    } else {
      std::cerr << "roomcat upload: bad argument '" << args[i] << "'\n" << kUsage;
      return kExitUsage;
    }
  }
  if (!dataset_dir.empty()) {
    auto dataset = sim::LoadDataset(dataset_dir);
    if (!dataset.ok()) return Fail(dataset.status());
    room_dirs = SplitByFlat(*dataset, test_every).first;
  }
  if (room_dirs.empty()) {
    std::cerr << kUsage;
    return kExitUsage;
  }
  auto client = RoomcatClient::Connect(options);
  if (!client.ok()) {
    std::cerr << "roomcat: " << client.status().message() << "\n";
    return kExitUsage;
  }
  ProgressBar bar("uploading");
  for (std::size_t r = 0; r < room_dirs.size(); ++r) {
    auto room = sim::LoadRoom(room_dirs[r]);
    if (!room.ok()) return Fail(room.status());
    auto up = (*client)->UploadSession(sensor::ToProto(room->session));
    if (!up.ok()) return Fail(up.status().WithContext("room " + room->metadata.room_id()));
    bar.Update(static_cast<double>(r + 1) / room_dirs.size(), room->metadata.room_id());
  }
  bar.Done(std::to_string(room_dirs.size()) + " rooms");
  std::cout << "uploaded " << room_dirs.size() << " training sessions\n";
  return kExitOk;
}

int RunRetrain(const ClientOptions& options, const std::vector<std::string>& args) {
  v1::RetrainRequest request;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--activate") {
      request.set_activate(true);
    } else if (args[i] == "--from-scratch") {
      request.set_from_scratch(true);
    } else if (args[i] == "--category" && i + 1 < args.size()) {
      request.add_categories(args[++i]);
    } else {
      std::cerr << "roomcat retrain: bad argument '" << args[i]
                << "'\nusage: roomcat retrain [--activate] [--from-scratch] [--category NAME]...\n"
                   "  Default: incremental, learns the stored sessions the active dictionary has\n"
                   "  not seen on top of it (mini-batch MCABE). --from-scratch relearns every\n"
                   "  stored session (new vocabulary too); --category limits the sessions used.\n";
      return kExitUsage;
    }
  }
  auto client = RoomcatClient::Connect(options);
  if (!client.ok()) {
    std::cerr << "roomcat: " << client.status().message() << "\n";
    return kExitUsage;
  }
  ProgressBar bar("retraining");
  auto last = (*client)->Retrain(request, [&](const v1::RetrainProgress& p) {
    bar.Update(p.fraction(), p.stage());
  });
  if (!last.ok()) return Fail(last.status());
  bar.Done(last->message());
  std::cout << "new dictionary version " << last->new_version() << " (" << last->message()
            << ")\n";
  return kExitOk;
}

}  // namespace roomcat::client
