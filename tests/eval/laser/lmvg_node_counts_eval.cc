// LMVG sizes per category (like the paper's Fig. 10) on a simulated dataset:
// every room's session → short tours → local maps → LMVGs (SPEC §4–6); the
// number of nodes of each LMVG is counted per category. The part vocabulary
// is learned from a sample of the dataset's own scans.
//
// usage: laser_lmvg_node_counts_eval (--dataset DIR | --build DIR [--plans P])
//            [--svg FILE] [--vocabulary-scans N]
// --build makes the dr-like preset (seed 1, no images) into DIR first; P
// defaults to $ROOMCAT_SHARED_DATA/r2v/plans, or ../shared/data/r2v/plans
// beside the project root.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/categories.h"
#include "core/laser/pipeline.h"
#include "core/laser/vocabulary.h"
#include "core/lmvg/render.h"
#include "core/sim/dataset.h"
#include "core/sim/dataset_builder.h"

namespace {

using roomcat::Status;

int Fail(const Status& s) {
  std::fprintf(stderr, "%s\n", s.ToString().c_str());
  return 1;
}

// A grouped histogram of node counts (bins of `bin` nodes), one bar colour per
// category.
std::string HistogramSvg(const std::map<std::string, std::vector<int>>& counts,
                         const std::vector<std::string>& order, int bin) {
  int max_nodes = 1;
  for (const auto& [c, v] : counts) {
    for (int n : v) max_nodes = std::max(max_nodes, n);
  }
  const int bins = max_nodes / bin + 1;
  std::map<std::string, std::vector<int>> hist;
  int peak = 1;
  for (const auto& [c, v] : counts) {
    auto& h = hist[c];
    h.assign(bins, 0);
    for (int n : v) peak = std::max(peak, ++h[n / bin]);
  }
  const char* colours[] = {"#e6194b", "#3cb44b", "#4363d8", "#f58231",
                           "#911eb4", "#42d4f4", "#f032e6", "#bfef45"};
  const double w = 900, h = 420, left = 60, bottom = 50, top = 30;
  const double group = (w - left - 20) / bins;
  const double bar = group / (order.size() + 1);
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w
      << "\" height=\"" << h
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect "
         "width=\"100%\" height=\"100%\" "
         "fill=\"white\"/>\n<text x=\""
      << left
      << "\" y=\"18\" font-size=\"14\">LMVGs per category by size "
         "(nodes)</text>\n";
  const double plot_h = h - bottom - top;
  for (std::size_t c = 0; c < order.size(); ++c) {
    const auto it = hist.find(order[c]);
    if (it == hist.end()) continue;
    for (int b = 0; b < bins; ++b) {
      const double bh = plot_h * it->second[b] / peak;
      out << "<rect x=\"" << left + b * group + c * bar << "\" y=\""
          << h - bottom - bh << "\" width=\"" << bar << "\" height=\"" << bh
          << "\" fill=\"" << colours[c % 8] << "\"/>\n";
    }
    out << "<rect x=\"" << w - 120 << "\" y=\"" << top + 16 * c
        << "\" width=\"10\" height=\"10\" fill=\"" << colours[c % 8]
        << "\"/><text x=\"" << w - 105 << "\" y=\"" << top + 16 * c + 9 << "\">"
        << order[c] << " (" << counts.at(order[c]).size() << ")</text>\n";
  }
  for (int b = 0; b <= bins; b += std::max(1, bins / 10)) {
    out << "<text x=\"" << left + b * group << "\" y=\"" << h - bottom + 15
        << "\">" << b * bin << "</text>\n";
  }
  out << "<text x=\"10\" y=\"" << top + 10 << "\">" << peak
      << "</text><text x=\"10\" y=\"" << h - bottom
      << "\">0</text>\n<line x1=\"" << left << "\" y1=\"" << h - bottom
      << "\" x2=\"" << w - 20 << "\" y2=\"" << h - bottom
      << "\" stroke=\"black\"/>\n</svg>\n";
  return out.str();
}

// $ROOMCAT_SHARED_DATA, or ../shared/data beside the project root.
std::filesystem::path SharedData() {
  const char* env = std::getenv("ROOMCAT_SHARED_DATA");
  if (env != nullptr && *env != '\0') return env;
  return std::filesystem::path(ROOMCAT_SOURCE_DIR) / ".." / "shared" / "data";
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dataset_dir, build_dir,
      plans = SharedData() / "r2v" / "plans", svg;
  int vocabulary_scans = 1500;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--dataset")
      dataset_dir = argv[i + 1];
    else if (a == "--build")
      build_dir = argv[i + 1];
    else if (a == "--plans")
      plans = argv[i + 1];
    else if (a == "--svg")
      svg = argv[i + 1];
    else if (a == "--vocabulary-scans")
      vocabulary_scans = std::atoi(argv[i + 1]);
  }
  if (dataset_dir.empty() == build_dir.empty()) {
    std::fprintf(
        stderr,
        "usage: %s (--dataset DIR | --build DIR [--plans P]) [--svg FILE]\n",
        argv[0]);
    return 2;
  }
  if (!build_dir.empty()) {
    roomcat::sim::DatasetBuildOptions o;
    o.preset = "dr-like";
    o.out = build_dir;
    o.plans_dir = plans;
    o.images = "none";
    auto m = roomcat::sim::BuildDataset(o);
    if (!m.ok()) return Fail(m.status());
    dataset_dir = build_dir;
  }
  auto dataset = roomcat::sim::LoadDataset(dataset_dir);
  if (!dataset.ok()) return Fail(dataset.status());
  roomcat::sim::LoadRoomOptions lo;
  lo.images = false;
  std::vector<roomcat::sim::DatasetRoom> rooms;
  std::size_t total_scans = 0;
  for (const auto& dir : dataset->room_dirs) {
    auto room = roomcat::sim::LoadRoom(dir, lo);
    if (!room.ok()) return Fail(room.status());
    total_scans += room->session.scans.size();
    rooms.push_back(std::move(room).value());
  }
  // Vocabulary from an even sample of all scans.
  const std::size_t step =
      std::max<std::size_t>(1, total_scans / vocabulary_scans);
  std::vector<roomcat::laser::ScanView> views;
  std::size_t k = 0;
  for (const auto& r : rooms) {
    for (const auto& s : r.session.scans) {
      if (k++ % step == 0) views.push_back(roomcat::laser::ViewOf(s));
    }
  }
  auto vocabulary = roomcat::laser::Vocabulary::LearnFromScans(views);
  if (!vocabulary.ok()) return Fail(vocabulary.status());
  std::map<std::string, std::vector<int>> counts;
  for (const auto& r : rooms) {
    auto tours = roomcat::laser::BuildSessionLmvgs(r.session, *vocabulary);
    if (!tours.ok()) return Fail(tours.status().WithContext(r.dir.string()));
    const std::string cat = r.session.category.value_or("?");
    for (const auto& t : *tours) counts[cat].push_back(t.graph.size());
  }
  std::vector<std::string> order;
  for (const auto& c : roomcat::CategorySet::Default().categories()) {
    if (counts.count(c.name)) order.push_back(c.name);
  }
  for (const auto& [c, v] : counts) {
    if (std::find(order.begin(), order.end(), c) == order.end())
      order.push_back(c);
  }
  std::printf("vocabulary from %zu scans; %zu rooms\n\n", views.size(),
              rooms.size());
  std::printf(
      "| category | LMVGs | nodes min | median | mean | max "
      "|\n|---|---|---|---|---|---|\n");
  for (const auto& c : order) {
    auto v = counts[c];
    std::sort(v.begin(), v.end());
    double mean = 0;
    for (int n : v) mean += n;
    mean /= v.size();
    std::printf("| %s | %zu | %d | %d | %.1f | %d |\n", c.c_str(), v.size(),
                v.front(), v[v.size() / 2], mean, v.back());
  }
  if (!svg.empty()) {
    const Status s =
        roomcat::lmvg::WriteTextFile(svg, HistogramSvg(counts, order, 10));
    if (!s.ok()) return Fail(s);
    std::printf("\nwrote %s\n", svg.string().c_str());
  }
  return 0;
}
