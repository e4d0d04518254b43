#ifndef ROOMCAT_CORE_EVAL_PLOTS_H_
#define ROOMCAT_CORE_EVAL_PLOTS_H_

// SVG pictures of evaluation results (SPEC §11), written as plain SVG text:
// a confusion-matrix heat map, the fusion weight sweep (paper Fig. 14) and
// box plots of prediction confidences (paper Fig. 15).

#include <string>
#include <vector>

#include "core/common/categories.h"
#include "core/eval/fusion_eval.h"
#include "core/eval/metrics.h"

namespace roomcat::eval {

// Rows = true category, cells coloured and labelled with the row %.
std::string ConfusionSvg(const ConfusionMatrix& m,
                         const CategorySet& categories,
                         const std::string& title);

// Msr and Acc against w (0 = vision only, 1 = laser only); `marks` are
// vertical lines at chosen weights (e.g. the best-on-test w).
std::string WeightSweepSvg(const std::vector<WeightPoint>& sweep,
                           const std::vector<double>& marks,
                           const std::string& title);

struct BoxSeries {
  std::string name;
  std::vector<double> values;
};
// One box per series: median, quartiles, whiskers at 1.5 IQR, outliers as
// dots, the mean as a cross. Values on a 0..1 axis.
std::string BoxPlotSvg(const std::vector<BoxSeries>& series,
                       const std::string& title, const std::string& y_label);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_PLOTS_H_
