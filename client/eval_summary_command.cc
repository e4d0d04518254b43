#include "client/eval_summary_command.h"

#include <cctype>
#include <filesystem>
#include <iostream>
#include <set>

#include "core/eval/plots.h"
#include "core/eval/report.h"
#include "core/eval/summary.h"

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;

constexpr char kUsage[] =
    "usage: roomcat eval summarize [--out DIR] [--against CONFIG] DRAW [DRAW ...]\n"
    "  DRAW: [NAME=]REPORT_DIR[,REPORT_DIR...], the report directories of\n"
    "  `roomcat eval` runs on one dataset draw (each holds predictions.tsv).\n"
    "  A configuration is named REPORT_DIR's name/run, e.g. best-tau/laser_mcabe,\n"
    "  so every draw must have report directories of the same names. NAME\n"
    "  defaults to the name of the directory holding the first REPORT_DIR.\n"
    "  Prints, and writes to DIR/report.md with a pooled confusion SVG per\n"
    "  configuration: Msr / Acc / Std per draw, mean ± sd over the draws, and\n"
    "  all draws' rooms pooled; and each configuration against CONFIG (default\n"
    "  the first), draw by draw: mean Δ Msr and Δ Std, draws won.\n"
    "  e.g. roomcat eval summarize --out summary s4/best-tau,s4/baselines \\\n"
    "           s5/best-tau,s5/baselines\n";

int Fail(const Status& s) {
  std::cerr << "roomcat eval summarize: " << s.ToString() << "\n";
  return 1;
}

int Usage(const std::string& why) {
  std::cerr << "roomcat eval summarize: " << why << "\n" << kUsage;
  return 2;
}

// "a/b/" → "b".
std::string NameOf(const fs::path& p) {
  fs::path q = p.lexically_normal();
  if (q.has_filename()) return q.filename().string();
  return q.parent_path().filename().string();
}

fs::path Trimmed(const fs::path& p) {
  fs::path q = p.lexically_normal();
  return q.has_filename() ? q : q.parent_path();
}

// A file name for a configuration: letters, digits, '-', '_' kept.
std::string FileSafe(const std::string& run) {
  std::string out;
  for (char c : run) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out;
}

}  // namespace

int RunEvalSummarizeCommand(const std::vector<std::string>& args) {
  fs::path out;
  std::string against;
  std::vector<std::string> specs;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--out") {
      if (i + 1 >= args.size()) return Usage("--out needs a directory");
      out = args[++i];
      continue;
    }
    if (a == "--against") {
      if (i + 1 >= args.size()) return Usage("--against needs a configuration");
      against = args[++i];
      continue;
    }
    if (!a.empty() && a[0] == '-') return Usage("unknown option '" + a + "'");
    specs.push_back(a);
  }
  if (specs.empty()) return Usage("no draw given");
  std::error_code ec;
  if (!out.empty() &&
      (fs::exists(out / "predictions.tsv", ec) || fs::exists(out / "report.md", ec))) {
    return Usage("--out " + out.string() +
                 " holds a predictions.tsv or report.md: it is a report directory, and its "
                 "report.md would be overwritten; give another directory");
  }

  std::vector<eval::LabelledTable> draws;
  std::set<std::string> names;
  for (const std::string& spec : specs) {
    std::string name, list = spec;
    if (const size_t eq = spec.find('='); eq != std::string::npos) {
      name = spec.substr(0, eq);
      list = spec.substr(eq + 1);
      if (name.empty()) return Usage("empty draw name in '" + spec + "'");
    }
    std::vector<eval::LabelledTable> reports;
    std::set<std::string> labels;
    for (size_t start = 0; start <= list.size();) {
      size_t comma = list.find(',', start);
      if (comma == std::string::npos) comma = list.size();
      const std::string dir = list.substr(start, comma - start);
      start = comma + 1;
      if (dir.empty()) return Usage("empty report directory in '" + spec + "'");
      auto table = eval::ReadPredictions(dir);
      if (!table.ok()) return Fail(table.status());
      // A report directory, or a predictions.tsv named by its directory.
      const fs::path report =
          fs::is_directory(dir, ec) ? Trimmed(dir) : Trimmed(dir).parent_path();
      const std::string label = NameOf(report);
      if (label.empty()) return Usage("cannot name the report '" + dir + "'");
      if (!labels.insert(label).second) {
        return Usage("two report directories named '" + label + "' in '" +
                     spec + "': their configurations would have one name");
      }
      if (reports.empty() && name.empty()) name = NameOf(report.parent_path());
      reports.push_back({label, std::move(*table)});
    }
    if (name.empty()) name = "draw" + std::to_string(draws.size() + 1);
    if (!names.insert(name).second) {
      return Usage("two draws named '" + name + "'; name them NAME=DIRS");
    }
    auto joined = eval::JoinReports(reports);
    if (!joined.ok()) return Fail(joined.status().WithContext("draw " + name));
    draws.push_back({name, std::move(*joined)});
  }
  auto summary = eval::SummarizeDraws(draws);
  if (!summary.ok()) return Fail(summary.status());
  auto rendered = eval::DrawsSummaryMarkdown(*summary, against);
  if (!rendered.ok()) return Fail(rendered.status().WithContext("--against"));
  const std::string& md = *rendered;
  if (!out.empty()) {
    fs::create_directories(out, ec);
    if (ec) return Fail(InvalidArgumentError("cannot create --out " + out.string() + ": " + ec.message()));
    std::set<std::string> files;
    for (const eval::RunSummary& r : summary->runs) {
      // Two configurations may make one file name (a/b_c, a_b/c): suffix.
      std::string file = "pooled_" + FileSafe(r.run);
      for (int i = 2; !files.insert(file).second; ++i)
        file = "pooled_" + FileSafe(r.run) + "_" + std::to_string(i);
      const Status s = eval::WriteTextFile(
          out / (file + ".svg"),
          eval::ConfusionSvg(r.pooled, summary->categories,
                             r.run + ", " + std::to_string(draws.size()) + " draws pooled"));
      if (!s.ok()) return Fail(s);
    }
    const Status s = eval::WriteTextFile(out / "report.md", md);
    if (!s.ok()) return Fail(s);
  }
  std::cout << md;
  return 0;
}

}  // namespace roomcat::client
