#include "client/render_lmvg_command.h"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "core/laser/pipeline.h"
#include "core/laser/vocabulary_proto.h"
#include "core/lmvg/lmvg_proto.h"
#include "core/lmvg/render.h"
#include "core/sensor/carmen.h"

namespace roomcat::client {
namespace {

constexpr const char* kName = "roomcat render lmvg";

void Usage() {
  std::fprintf(
      stderr,
      "usage: %s (--lmvg FILE.pb | --carmen LOG --vocabulary FILE [--first K] "
      "[--scans N]) --out FILE.svg\n",
      kName);
}

bool ParseCount(const std::string& flag, const std::string& v, int* out) {
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), *out);
  if (ec != std::errc() || p != v.data() + v.size() || *out < 0) {
    std::fprintf(stderr, "%s: %s must be a non-negative integer\n", kName,
                 flag.c_str());
    return false;
  }
  return true;
}

int Fail(const Status& s) {
  std::fprintf(stderr, "%s: %s\n", kName, s.ToString().c_str());
  return 1;
}

}  // namespace

int RunRenderLmvgCommand(const std::vector<std::string>& args) {
  std::map<std::string, std::string> flags;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if ((a == "--lmvg" || a == "--carmen" || a == "--vocabulary" ||
         a == "--first" || a == "--scans" || a == "--out") &&
        i + 1 < args.size()) {
      flags[a] = args[++i];
    } else {
      Usage();
      return 2;
    }
  }
  const bool from_file = flags.count("--lmvg") > 0;
  const bool from_log =
      flags.count("--carmen") > 0 && flags.count("--vocabulary") > 0;
  if (!flags.count("--out") || from_file == from_log) {
    Usage();
    return 2;
  }
  lmvg::Graph graph;
  lmvg::MapLayer map;
  if (from_file) {
    std::ifstream f(flags["--lmvg"], std::ios::binary);
    if (!f) return Fail(NotFoundError("cannot open " + flags["--lmvg"]));
    std::ostringstream ss;
    ss << f.rdbuf();
    v1::Lmvg proto;
    if (!proto.ParseFromString(ss.str())) {
      return Fail(
          InvalidArgumentError(flags["--lmvg"] + " is not a roomcat.v1.Lmvg"));
    }
    auto g = lmvg::FromProto(proto);
    if (!g.ok()) return Fail(g.status().WithContext(flags["--lmvg"]));
    graph = std::move(g).value();
  } else {
    int first = 0, scans = laser::LocalMapOptions{}.scans_per_map;
    if (flags.count("--first") &&
        !ParseCount("--first", flags["--first"], &first))
      return 2;
    if (flags.count("--scans") &&
        !ParseCount("--scans", flags["--scans"], &scans))
      return 2;
    auto vocabulary = laser::LoadVocabulary(flags["--vocabulary"]);
    if (!vocabulary.ok()) return Fail(vocabulary.status());
    auto session = sensor::ReadCarmenSession(flags["--carmen"]);
    if (!session.ok()) return Fail(session.status());
    const int n = static_cast<int>(session->scans.size());
    if (first >= n || scans == 0) {
      return Fail(InvalidArgumentError("--first " + std::to_string(first) +
                                       " / --scans " + std::to_string(scans) +
                                       ": the log has " + std::to_string(n) +
                                       " scans"));
    }
    scans = std::min(scans, n - first);
    const auto odometry = laser::OdometryAtScans(*session);
    auto tour = laser::BuildTourLmvg(*session, odometry, first, scans,
                                     *vocabulary, laser::PipelineOptions{});
    if (!tour.ok()) return Fail(tour.status());
    graph = std::move(tour->graph);
    map.points = std::move(tour->map.points);
    map.parts = std::move(tour->map.parts);
  }
  const Status s =
      lmvg::WriteTextFile(flags["--out"], lmvg::RenderSvg(graph, map));
  if (!s.ok()) return Fail(s);
  int visible = 0;
  for (int i = 0; i < graph.size(); ++i) {
    for (int j = i + 1; j < graph.size(); ++j) visible += graph.Visible(i, j);
  }
  std::printf("wrote %s (%d nodes, %d visible edges)\n", flags["--out"].c_str(),
              graph.size(), visible);
  return 0;
}

}  // namespace roomcat::client
