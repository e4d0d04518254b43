#ifndef ROOMCAT_CORE_EVAL_REPORT_H_
#define ROOMCAT_CORE_EVAL_REPORT_H_

// Markdown in the shape of the paper's tables (SPEC §11): a confusion
// matrix in % of the true row, and a Msr / Acc / Std table.

#include <filesystem>
#include <string>
#include <vector>

#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/eval/metrics.h"

namespace roomcat::eval {

std::string ConfusionMarkdown(const ConfusionMatrix& m,
                              const CategorySet& categories);
// v with two decimals, as every table of the reports prints it.
std::string Fixed2(double v);
// "Msr 61.59 %, Acc 53.66 %, Std 23.50 %".
std::string MeasuresLine(const Measures& m);
// "95 % interval (2000 stratified bootstrap resamples of the test rooms): Msr a–b, …".
std::string IntervalLine(const MeasuresInterval& i);

struct MeasuresRow {
  std::string name;
  Measures measures;
  std::string note;
};
std::string MeasuresTable(const std::string& first_column,
                          const std::vector<MeasuresRow>& rows);

Status WriteTextFile(const std::filesystem::path& path,
                     const std::string& text);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_REPORT_H_
