#include "core/eval/report.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace roomcat::eval {
namespace {

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

std::string Fixed2(double v) { return Fmt(v); }

std::string ConfusionMarkdown(const ConfusionMatrix& m,
                              const CategorySet& categories) {
  const int k = m.num_categories();
  const bool none = m.has_no_answers();
  std::ostringstream s;
  s << "| true \\ predicted |";
  for (int c = 0; c < k; ++c) s << " " << categories.abbrev(c) << " |";
  if (none) s << " no answer |";
  s << " rooms |\n|---|";
  for (int c = 0; c < k + (none ? 1 : 0); ++c) s << "---|";
  s << "---|\n";
  for (int t = 0; t < k; ++t) {
    s << "| " << categories.abbrev(t) << " |";
    for (int c = 0; c < k; ++c) {
      const std::string v = Fmt(m.Percent(t, c));
      s << " " << (c == t ? "**" + v + "**" : v) << " |";
    }
    if (none) s << " " << Fmt(m.NoAnswerPercent(t)) << " |";
    s << " " << m.row_total(t) << " |\n";
  }
  return s.str();
}

std::string MeasuresLine(const Measures& m) {
  return "Msr " + Fmt(m.msr) + " %, Acc " + Fmt(m.acc) + " %, Std " +
         Fmt(m.std) + " %";
}

std::string IntervalLine(const MeasuresInterval& i) {
  return std::to_string(std::lround(100 * i.level)) + " % interval (" + std::to_string(i.resamples) +
         " bootstrap resamples of the test rooms within each category): Msr " + Fmt(i.lo.msr) +
         "–" + Fmt(i.hi.msr) + ", Acc " + Fmt(i.lo.acc) + "–" + Fmt(i.hi.acc) + ", Std " +
         Fmt(i.lo.std) + "–" + Fmt(i.hi.std);
}

std::string MeasuresTable(const std::string& first_column,
                          const std::vector<MeasuresRow>& rows) {
  std::ostringstream s;
  s << "| " << first_column
    << " | Msr | Acc | Std | note |\n|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    s << "| " << r.name << " | " << Fmt(r.measures.msr) << " | "
      << Fmt(r.measures.acc) << " | " << Fmt(r.measures.std) << " | " << r.note
      << " |\n";
  }
  return s.str();
}

Status WriteTextFile(const std::filesystem::path& path,
                     const std::string& text) {
  if (!path.parent_path().empty())
    std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::trunc);
  out << text;
  out.flush();
  if (!out) return InternalError("cannot write " + path.string());
  return Status::Ok();
}

}  // namespace roomcat::eval
