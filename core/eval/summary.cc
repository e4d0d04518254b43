#include "core/eval/summary.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

#include "core/eval/report.h"

namespace roomcat::eval {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SplitTabs(std::string_view line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t tab = line.find('\t', start);
    out.emplace_back(line.substr(start, tab == std::string_view::npos
                                            ? std::string_view::npos
                                            : tab - start));
    if (tab == std::string_view::npos) return out;
    start = tab + 1;
  }
}

bool EndsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Mean and sample sd as the paper's Msr / Std of a diagonal (one
// computation for both); `v` is never empty here (at least one draw).
Spread SpreadOf(const std::vector<double>& v) {
  Spread s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  const Result<Measures> m = MeasuresFromDiagonal(v);
  if (m.ok()) {
    s.mean = m->msr;
    s.sd = m->std;
  }
  return s;
}

// The category set of a table's abbreviations: the default one when they
// are the paper's six, else names made from the abbreviations.
Result<CategorySet> CategoriesOf(const std::vector<std::string>& abbrevs) {
  const CategorySet& d = CategorySet::Default();
  bool is_default = static_cast<int>(abbrevs.size()) == d.size();
  for (int c = 0; is_default && c < d.size(); ++c)
    is_default = abbrevs[c] == d.abbrev(c);
  if (is_default) return d;
  std::vector<Category> cs;
  for (const std::string& a : abbrevs) {
    std::string name;
    for (char ch : a)
      name += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    cs.push_back({name, a});
  }
  return CategorySet::Create(std::move(cs));
}

}  // namespace

Result<PredictionsTable> ParsePredictions(std::string_view text,
                                          const std::string& source) {
  std::vector<std::string_view> lines;
  for (size_t start = 0; start < text.size();) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view l = text.substr(start, end - start);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back(l);
    start = end + 1;
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  if (lines.empty()) return InvalidArgumentError(source + ": empty, no header");
  const std::vector<std::string> head = SplitTabs(lines[0]);
  if (head.size() < 4 || head[0] != "room" || head[1] != "flat_group" ||
      head[2] != "truth") {
    return InvalidArgumentError(
        source +
        ": line 1 is not a predictions header (room, flat_group, truth, then "
        "<run>_map and one <run>_<category> column per category)");
  }
  PredictionsTable t;
  // The first run fixes the category columns: every column after its _map
  // up to the next _map.
  if (!EndsWith(head[3], "_map") || head[3].size() == 4) {
    return InvalidArgumentError(source + ": line 1 column 4 '" + head[3] +
                                "' is not a <run>_map column");
  }
  {
    const std::string run0 = head[3].substr(0, head[3].size() - 4);
    for (size_t c = 4; c < head.size() && !EndsWith(head[c], "_map"); ++c) {
      if (head[c].rfind(run0 + "_", 0) != 0) {
        return InvalidArgumentError(source + ": line 1 column " +
                                    std::to_string(c + 1) + " '" + head[c] +
                                    "' does not belong to run '" + run0 + "'");
      }
      t.abbrevs.push_back(head[c].substr(run0.size() + 1));
    }
  }
  const size_t k = t.abbrevs.size();
  if (k == 0) {
    return InvalidArgumentError(source + ": run column '" + head[3] +
                                "' has no category columns after it");
  }
  if ((head.size() - 3) % (k + 1) != 0) {
    return InvalidArgumentError(
        source + ": line 1 has " + std::to_string(head.size()) +
        " columns; with " + std::to_string(k) +
        " categories each run needs " + std::to_string(k + 1));
  }
  for (size_t c = 3; c < head.size(); c += k + 1) {
    if (!EndsWith(head[c], "_map") || head[c].size() == 4) {
      return InvalidArgumentError(source + ": line 1 column " +
                                  std::to_string(c + 1) + " '" + head[c] +
                                  "' should be a <run>_map column");
    }
    const std::string run = head[c].substr(0, head[c].size() - 4);
    for (size_t j = 0; j < k; ++j) {
      if (head[c + 1 + j] != run + "_" + t.abbrevs[j]) {
        return InvalidArgumentError(
            source + ": line 1 column " + std::to_string(c + 2 + j) + " is '" +
            head[c + 1 + j] + "', expected '" + run + "_" + t.abbrevs[j] + "'");
      }
    }
    if (std::find(t.runs.begin(), t.runs.end(), run) != t.runs.end())
      return InvalidArgumentError(source + ": run '" + run + "' appears twice");
    t.runs.push_back(run);
  }
  // Abbreviations must make a valid, duplicate-free category set.
  RC_RETURN_IF_ERROR(CategoriesOf(t.abbrevs).status().WithContext(source));
  auto category = [&](const std::string& v, size_t line,
                      size_t col) -> Result<CategoryId> {
    for (size_t j = 0; j < k; ++j)
      if (t.abbrevs[j] == v) return static_cast<CategoryId>(j);
    return InvalidArgumentError(source + ": line " + std::to_string(line) +
                                " column " + std::to_string(col) + ": '" + v +
                                "' is not one of the header's categories");
  };
  t.answers.assign(t.runs.size(), {});
  std::map<std::string, size_t> seen;
  for (size_t l = 1; l < lines.size(); ++l) {
    const std::vector<std::string> f = SplitTabs(lines[l]);
    if (f.size() != head.size()) {
      return InvalidArgumentError(
          source + ": line " + std::to_string(l + 1) + " has " +
          std::to_string(f.size()) + " columns, the header " +
          std::to_string(head.size()));
    }
    if (f[0].empty())
      return InvalidArgumentError(source + ": line " + std::to_string(l + 1) +
                                  ": empty room name");
    if (auto [it, fresh] = seen.emplace(f[0], l + 1); !fresh) {
      return InvalidArgumentError(source + ": line " + std::to_string(l + 1) +
                                  ": room '" + f[0] + "' already on line " +
                                  std::to_string(it->second));
    }
    t.rooms.push_back(f[0]);
    RC_ASSIGN_OR_RETURN(const CategoryId truth, category(f[2], l + 1, 3));
    t.truth.push_back(truth);
    for (size_t r = 0; r < t.runs.size(); ++r) {
      const size_t col = 3 + r * (k + 1);
      if (f[col] == "-") {
        t.answers[r].push_back(-1);
        continue;
      }
      RC_ASSIGN_OR_RETURN(const CategoryId a, category(f[col], l + 1, col + 1));
      t.answers[r].push_back(a);
    }
  }
  if (t.rooms.empty())
    return InvalidArgumentError(source + ": a header and no room");
  return t;
}

Result<PredictionsTable> ReadPredictions(const fs::path& path) {
  fs::path file = path;
  std::error_code ec;
  if (fs::is_directory(path, ec)) file = path / "predictions.tsv";
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    return NotFoundError("cannot read " + file.string() +
                         (fs::is_directory(path, ec)
                              ? " (a report directory of roomcat eval holds "
                                "predictions.tsv)"
                              : ""));
  }
  std::stringstream s;
  s << in.rdbuf();
  return ParsePredictions(s.str(), file.string());
}

Result<PredictionsTable> JoinReports(const std::vector<LabelledTable>& reports) {
  if (reports.empty()) return InvalidArgumentError("no report to join");
  PredictionsTable out = reports[0].table;
  out.runs.clear();
  out.answers.clear();
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < out.rooms.size(); ++i) index[out.rooms[i]] = i;
  for (const LabelledTable& r : reports) {
    const PredictionsTable& t = r.table;
    if (t.abbrevs != out.abbrevs) {
      return InvalidArgumentError("report '" + r.label +
                                  "' has other categories than '" +
                                  reports[0].label + "'");
    }
    if (t.rooms.size() != out.rooms.size()) {
      return InvalidArgumentError(
          "report '" + r.label + "' has " + std::to_string(t.rooms.size()) +
          " rooms, '" + reports[0].label + "' " +
          std::to_string(out.rooms.size()) + ": not the same draw");
    }
    // Answers in the first report's room order.
    std::vector<size_t> where(t.rooms.size());
    for (size_t i = 0; i < t.rooms.size(); ++i) {
      auto it = index.find(t.rooms[i]);
      if (it == index.end()) {
        return InvalidArgumentError("room '" + t.rooms[i] + "' of report '" +
                                    r.label + "' is not in '" +
                                    reports[0].label + "': not the same draw");
      }
      if (t.truth[i] != out.truth[it->second]) {
        return InvalidArgumentError("room '" + t.rooms[i] + "' is " +
                                    t.abbrevs[t.truth[i]] + " in '" + r.label +
                                    "' but " + out.abbrevs[out.truth[it->second]] +
                                    " in '" + reports[0].label + "'");
      }
      where[it->second] = i;
    }
    for (size_t run = 0; run < t.runs.size(); ++run) {
      const std::string name = r.label + "/" + t.runs[run];
      if (std::find(out.runs.begin(), out.runs.end(), name) != out.runs.end())
        return InvalidArgumentError("run '" + name + "' given twice");
      out.runs.push_back(name);
      std::vector<CategoryId> a(out.rooms.size());
      for (size_t i = 0; i < a.size(); ++i) a[i] = t.answers[run][where[i]];
      out.answers.push_back(std::move(a));
    }
  }
  return out;
}

Result<DrawsSummary> SummarizeDraws(const std::vector<LabelledTable>& draws) {
  if (draws.empty()) return InvalidArgumentError("no draw to summarize");
  DrawsSummary s;
  const PredictionsTable& first = draws[0].table;
  RC_ASSIGN_OR_RETURN(s.categories, CategoriesOf(first.abbrevs));
  const int k = s.categories.size();
  for (const LabelledTable& d : draws) {
    if (d.table.abbrevs != first.abbrevs) {
      return InvalidArgumentError("draw '" + d.label +
                                  "' has other categories than '" +
                                  draws[0].label + "'");
    }
    for (const std::string& run : d.table.runs) {
      if (std::find(first.runs.begin(), first.runs.end(), run) ==
          first.runs.end()) {
        return InvalidArgumentError("run '" + run + "' is in draw '" +
                                    d.label + "' but not in '" +
                                    draws[0].label + "'");
      }
    }
    s.draws.push_back(d.label);
  }
  for (const std::string& run : first.runs) {
    RunSummary r;
    r.run = run;
    r.pooled = ConfusionMatrix(k);
    std::vector<double> msr, acc, spread;
    for (const LabelledTable& d : draws) {
      const auto it = std::find(d.table.runs.begin(), d.table.runs.end(), run);
      if (it == d.table.runs.end()) {
        return InvalidArgumentError("run '" + run + "' is in draw '" +
                                    draws[0].label + "' but not in '" +
                                    d.label + "'");
      }
      const auto& answers = d.table.answers[it - d.table.runs.begin()];
      ConfusionMatrix m(k);
      for (size_t i = 0; i < d.table.rooms.size(); ++i) {
        RC_RETURN_IF_ERROR(m.Add(d.table.truth[i], answers[i]));
        RC_RETURN_IF_ERROR(r.pooled.Add(d.table.truth[i], answers[i]));
      }
      RC_ASSIGN_OR_RETURN(const Measures ms, ComputeMeasures(m));
      r.per_draw.push_back(ms);
      msr.push_back(ms.msr);
      acc.push_back(ms.acc);
      spread.push_back(ms.std);
    }
    r.msr = SpreadOf(msr);
    r.acc = SpreadOf(acc);
    r.std = SpreadOf(spread);
    RC_ASSIGN_OR_RETURN(r.pooled_measures, ComputeMeasures(r.pooled));
    s.runs.push_back(std::move(r));
  }
  return s;
}

Result<std::vector<PairedDifference>> PairedDifferences(
    const DrawsSummary& s, const std::string& reference) {
  const RunSummary* ref = nullptr;
  std::string known;
  for (const RunSummary& r : s.runs) {
    if (r.run == reference) ref = &r;
    known += (known.empty() ? "" : ", ") + r.run;
  }
  if (ref == nullptr) {
    return NotFoundError("no configuration '" + reference +
                         "' to compare against (known: " + known + ")");
  }
  std::vector<PairedDifference> out;
  for (const RunSummary& r : s.runs) {
    if (&r == ref) continue;
    PairedDifference d{r.run, ref->run};
    std::vector<double> dm, ds;
    for (size_t i = 0; i < r.per_draw.size(); ++i) {
      dm.push_back(r.per_draw[i].msr - ref->per_draw[i].msr);
      ds.push_back(r.per_draw[i].std - ref->per_draw[i].std);
      if (dm.back() > 0) ++d.higher_msr;
      if (ds.back() < 0) ++d.lower_std;
    }
    d.msr = SpreadOf(dm);
    d.std = SpreadOf(ds);
    out.push_back(std::move(d));
  }
  return out;
}

Result<std::string> DrawsSummaryMarkdown(const DrawsSummary& s,
                                         const std::string& reference) {
  if (s.runs.empty()) return InvalidArgumentError("no configuration to report");
  RC_ASSIGN_OR_RETURN(
      const std::vector<PairedDifference> paired,
      PairedDifferences(s, reference.empty() ? s.runs[0].run : reference));
  const size_t n = s.draws.size();
  std::ostringstream md;
  md << "# Over " << n << " draw" << (n == 1 ? "" : "s") << "\n\n"
     << "Draws:";
  for (const std::string& d : s.draws) md << " `" << d << "`";
  md << ".\n\nMean ± standard deviation (n − 1) of each draw's figure, its "
        "range, and the figures of all draws' rooms pooled into one "
        "confusion matrix.\n\n"
     << "| configuration | Msr | Acc | Std | Msr range | Std range | pooled "
        "Msr / Acc / Std |\n|---|---|---|---|---|---|---|\n";
  auto pm = [](const Spread& x) { return Fixed2(x.mean) + " ± " + Fixed2(x.sd); };
  for (const RunSummary& r : s.runs) {
    md << "| " << r.run << " | " << pm(r.msr) << " | " << pm(r.acc) << " | "
       << pm(r.std) << " | " << Fixed2(r.msr.min) << "–" << Fixed2(r.msr.max)
       << " | " << Fixed2(r.std.min) << "–" << Fixed2(r.std.max) << " | "
       << Fixed2(r.pooled_measures.msr) << " / " << Fixed2(r.pooled_measures.acc)
       << " / " << Fixed2(r.pooled_measures.std) << " |\n";
  }
  md << "\n## Per draw (Msr / Std)\n\n| configuration |";
  for (const std::string& d : s.draws) md << " " << d << " |";
  md << "\n|---|";
  for (size_t i = 0; i < n; ++i) md << "---|";
  md << "\n";
  for (const RunSummary& r : s.runs) {
    md << "| " << r.run << " |";
    for (const Measures& m : r.per_draw)
      md << " " << Fixed2(m.msr) << " / " << Fixed2(m.std) << " |";
    md << "\n";
  }
  if (!paired.empty()) {
    md << "\n## Against " << paired[0].reference
       << " (paired by draw)\n\n"
          "| configuration | Δ Msr | draws with higher Msr | Δ Std | draws "
          "with lower Std |\n|---|---|---|---|---|\n";
    auto signed_pm = [](const Spread& x) {
      return (x.mean > 0 ? "+" : "") + Fixed2(x.mean) + " ± " + Fixed2(x.sd);
    };
    for (const PairedDifference& d : paired) {
      md << "| " << d.run << " | " << signed_pm(d.msr) << " | "
         << d.higher_msr << " of " << n << " | " << signed_pm(d.std) << " | "
         << d.lower_std << " of " << n << " |\n";
    }
  }
  md << "\n## Pooled confusion matrices\n\n"
        "Pooling averages each category's recall over the draws (weighted by "
        "its rooms) before the "
        "spread is taken, so the pooled Std is free of most of the sampling "
        "noise that inflates a single draw's Std (a category with 6 test "
        "rooms moves in steps of 16.7 points).\n\n";
  for (const RunSummary& r : s.runs) {
    md << "**" << r.run << "**\n\n"
       << ConfusionMarkdown(r.pooled, s.categories) << "\n"
       << MeasuresLine(r.pooled_measures) << "\n\n";
  }
  return md.str();
}

}  // namespace roomcat::eval
