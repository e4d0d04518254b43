#include "client/server_commands.h"

#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace roomcat::client {
namespace {

constexpr char kDictUsage[] =
    "usage: roomcat dict list\n"
    "       roomcat dict show [VERSION]          (default: the active one)\n"
    "       roomcat dict export VERSION --out FILE\n"
    "       roomcat dict import FILE\n"
    "       roomcat dict activate VERSION\n";

int Fail(const Status& s) {
  std::cerr << "roomcat: " << s.message() << "\n";
  return ExitCodeFor(s);
}

int Usage(const char* usage, const std::string& why) {
  std::cerr << "roomcat: " << why << "\n" << usage;
  return kExitUsage;
}

std::string FormatTime(int64_t unix_ms) {
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream out;
  out << std::put_time(&tm, "%Y-%m-%d %H:%M:%SZ");
  return out.str();
}

std::string ExemplarCounts(const v1::DictionaryInfo& info) {
  std::ostringstream out;
  int laser = 0, vision = 0;
  for (int n : info.laser_exemplars_per_category()) laser += n;
  for (int n : info.vision_exemplars_per_category()) vision += n;
  out << laser << " laser + " << vision << " vision exemplars, " << info.categories_size()
      << " categories";
  return out.str();
}

void PrintInfo(const v1::DictionaryInfo& info) {
  std::cout << "version      " << info.version() << (info.active() ? " (active)" : "") << "\n"
            << "sha256       " << info.content_sha256() << "\n"
            << "created      " << FormatTime(info.created_unix_ms()) << "\n"
            << "origin       " << info.origin()
            << (info.parent_version().empty() ? "" : " from " + info.parent_version()) << "\n"
            << "size         " << info.size_bytes() << " bytes\n"
            << "exemplars    " << ExemplarCounts(info) << "\n";
  std::cout << "per category ";
  for (int c = 0; c < info.categories_size(); ++c) {
    std::cout << (c ? ", " : "") << info.categories(c).name() << " "
              << (c < info.laser_exemplars_per_category_size()
                      ? info.laser_exemplars_per_category(c)
                      : 0)
              << "/"
              << (c < info.vision_exemplars_per_category_size()
                      ? info.vision_exemplars_per_category(c)
                      : 0);
  }
  std::cout << "  (laser/vision)\n";
  if (!info.has_parameters()) return;
  const v1::DictionaryParameters& p = info.parameters();
  const auto abbrev = [&](int c) {
    return c < info.categories_size() ? info.categories(c).abbrev() : std::to_string(c);
  };
  std::cout << "vision       " << (p.feature_extractor().empty() ? "none" : p.feature_extractor());
  if (p.vision_temperature() > 0) std::cout << ", tau " << p.vision_temperature();
  if (p.has_feature_config()) {
    const auto& f = p.feature_config();
    std::cout << " (" << f.model_file() << ", layer " << f.output_layer() << ", "
              << f.input_width() << "x" << f.input_height() << ")";
  }
  std::cout << "\nlaser tau    mean vote " << p.laser_temperature_mean_vote() << ", best vote "
            << p.laser_temperature_best_vote() << (p.laser_temperature_mean_vote() > 0 ? "" : " (none)")
            << "\n";
  for (const auto& b : p.laser_recall_balance()) {
    std::cout << "laser bal.   " << b.vote() << " vote, tau " << (b.temperature() ? "on " : "off") << ":";
    for (int c = 0; c < b.weight_size(); ++c) {
      std::cout << (c ? ", " : " ") << abbrev(c) << " " << std::setprecision(3) << b.weight(c);
    }
    std::cout << "\n";
  }
  if (p.fusion().empty()) {
    std::cout << "fusion       w " << p.laser_weight() << " for every rule, no fused balance "
              << "(nothing learned)\n";
  }
  for (const auto& f : p.fusion()) {
    std::cout << "fusion       " << f.vote() << " vote, tau " << (f.temperature() ? "on " : "off")
              << ", laser balance " << (f.laser_balance() ? "on " : "off") << ": w "
              << std::setprecision(2) << f.laser_weight() << " (" << f.weight_source() << ")"
              << ", fused balance";
    if (f.fused_balance().empty()) std::cout << " none";
    for (int c = 0; c < f.fused_balance_size(); ++c) {
      std::cout << (c ? ", " : " ") << abbrev(c) << " " << std::setprecision(3) << f.fused_balance(c);
    }
    std::cout << "\n";
  }
  if (!p.served().empty()) std::cout << "served as    " << p.served() << "\n";
}

}  // namespace

int ExitCodeFor(const Status& s) {
  switch (s.code()) {
    case StatusCode::kOk:
      return kExitOk;
    case StatusCode::kUnavailable:
      return kExitUnreachable;
    case StatusCode::kDeadlineExceeded:
      return kExitDeadline;
    default:
      return kExitFailed;
  }
}

int RunHealth(const ClientOptions& options, const std::vector<std::string>& args) {
  if (!args.empty()) return Usage("usage: roomcat health\n", "health takes no arguments");
  auto client = RoomcatClient::Connect(options);
  // Connect fails only on bad client options (address, deadline, CA file).
  if (!client.ok()) return Usage("", client.status().message());
  auto report = (*client)->Health();
  if (!report.ok()) return Fail(report.status());
  const auto& info = report->info;
  if (!report->info_error.empty()) {
    std::cout << "server       " << options.address << "\n"
              << "liveness     " << ServingStatusName(report->server) << "\n"
              << "categorizer  " << ServingStatusName(report->categorizer) << "\n"
              << "details      not shown: " << report->info_error << "\n";
    return report->server == grpc::health::v1::HealthCheckResponse::SERVING ? kExitOk
                                                                            : kExitNotServing;
  }
  std::cout << "server       " << options.address << " (roomcatd " << info.version() << ")\n"
            << "liveness     " << ServingStatusName(report->server) << "\n"
            << "categorizer  " << ServingStatusName(report->categorizer)
            << (info.active_dictionary().empty()
                    ? " (no active dictionary)"
                    : " (dictionary " + info.active_dictionary() + ")")
            << "\n"
            << "compute      " << info.compute_threads() << " threads\n"
            << "live RPCs    ";
  for (int i = 0; i < info.live_rpcs_size(); ++i) std::cout << (i ? ", " : "") << info.live_rpcs(i);
  std::cout << "\n";
  if (info.unimplemented_rpcs_size() > 0) {
    std::cout << "not yet      ";
    for (int i = 0; i < info.unimplemented_rpcs_size(); ++i) {
      std::cout << (i ? ", " : "") << info.unimplemented_rpcs(i);
    }
    std::cout << "\n";
  }
  return report->server == grpc::health::v1::HealthCheckResponse::SERVING ? kExitOk
                                                                          : kExitNotServing;
}

int RunDict(const ClientOptions& options, const std::vector<std::string>& args) {
  if (args.empty()) return Usage(kDictUsage, "dict needs a subcommand");
  const std::string& sub = args[0];
  auto client = RoomcatClient::Connect(options);
  // Connect fails only on bad client options (address, deadline, CA file).
  if (!client.ok()) return Usage("", client.status().message());
  if (sub == "list") {
    if (args.size() != 1) return Usage(kDictUsage, "dict list takes no arguments");
    auto list = (*client)->ListDictionaries();
    if (!list.ok()) return Fail(list.status());
    if (list->dictionaries().empty()) {
      std::cout << "no dictionaries stored\n";
      return kExitOk;
    }
    std::cout << std::left << std::setw(9) << "VERSION" << std::setw(8) << "ACTIVE"
              << std::setw(22) << "CREATED" << std::setw(14) << "ORIGIN" << std::setw(14)
              << "SHA256" << "EXEMPLARS\n";
    for (const auto& d : list->dictionaries()) {
      std::cout << std::left << std::setw(9) << d.version() << std::setw(8)
                << (d.active() ? "*" : "") << std::setw(22) << FormatTime(d.created_unix_ms())
                << std::setw(14) << d.origin() << std::setw(14)
                << d.content_sha256().substr(0, 12) << ExemplarCounts(d) << "\n";
    }
    return kExitOk;
  }
  if (sub == "show") {
    if (args.size() > 2) return Usage(kDictUsage, "dict show takes at most a version");
    auto info = (*client)->GetDictionary(args.size() == 2 ? args[1] : "");
    if (!info.ok()) return Fail(info.status());
    PrintInfo(*info);
    return kExitOk;
  }
  if (sub == "export") {
    if (args.size() != 4 || args[2] != "--out") {
      return Usage(kDictUsage, "dict export needs VERSION --out FILE");
    }
    auto exported = (*client)->ExportDictionary(args[1]);
    if (!exported.ok()) return Fail(exported.status());
    const std::string tmp = args[3] + ".part";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out.write(exported->second.data(), static_cast<std::streamsize>(exported->second.size()));
      if (!out) return Fail(Status(StatusCode::kInternal, "cannot write " + tmp));
    }
    if (std::rename(tmp.c_str(), args[3].c_str()) != 0) {
      return Fail(Status(StatusCode::kInternal, "cannot write " + args[3]));
    }
    std::cout << "exported " << exported->first.version() << " (" << exported->second.size()
              << " bytes, sha256 " << exported->first.content_sha256() << ") to " << args[3]
              << "\n";
    return kExitOk;
  }
  if (sub == "import") {
    if (args.size() != 2) return Usage(kDictUsage, "dict import needs FILE");
    std::ifstream in(args[1], std::ios::binary);
    if (!in) return Fail(Status(StatusCode::kNotFound, "cannot read " + args[1]));
    std::ostringstream bytes;
    bytes << in.rdbuf();
    auto info = (*client)->ImportDictionary(bytes.str(), v1::DictionaryInfo());
    if (!info.ok()) return Fail(info.status());
    std::cout << "imported as " << info->version() << " (sha256 " << info->content_sha256()
              << ")\n";
    return kExitOk;
  }
  if (sub == "activate") {
    if (args.size() != 2) return Usage(kDictUsage, "dict activate needs VERSION");
    auto info = (*client)->ActivateDictionary(args[1]);
    if (!info.ok()) return Fail(info.status());
    std::cout << info->version() << " is active\n";
    return kExitOk;
  }
  return Usage(kDictUsage, "unknown dict subcommand '" + sub + "'");
}

int RunWatch(const ClientOptions& options, const std::vector<std::string>& args) {
  constexpr char kUsage[] = "usage: roomcat watch [--count N]\n";
  long count = -1;
  if (args.size() == 2 && args[0] == "--count") {
    char* end = nullptr;
    count = std::strtol(args[1].c_str(), &end, 10);
    if (*end != '\0' || count <= 0) return Usage(kUsage, "--count must be a positive integer");
  } else if (!args.empty()) {
    return Usage(kUsage, "unexpected arguments");
  }
  auto client = RoomcatClient::Connect(options);
  // Connect fails only on bad client options (address, deadline, CA file).
  if (!client.ok()) return Usage("", client.status().message());
  long seen = 0;
  const Status s = (*client)->WatchDictionaries(true, [&](const v1::DictionaryEvent& e) {
    std::cout << v1::DictionaryEvent::Kind_Name(e.kind()) << " " << e.info().version() << " "
              << e.info().content_sha256().substr(0, 12) << " " << ExemplarCounts(e.info())
              << std::endl;
    return count < 0 || ++seen < count;
  });
  if (!s.ok()) return Fail(s);
  return kExitOk;
}

}  // namespace roomcat::client
