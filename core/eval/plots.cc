#include "core/eval/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace roomcat::eval {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

std::string Fmt(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// White → dark blue by fraction t in [0, 1].
std::string Blue(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const int r = static_cast<int>(std::lround(255 - t * (255 - 8)));
  const int g = static_cast<int>(std::lround(255 - t * (255 - 48)));
  const int b = static_cast<int>(std::lround(255 - t * (255 - 107)));
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (static_cast<double>(v.size()) - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

std::string ConfusionSvg(const ConfusionMatrix& m,
                         const CategorySet& categories,
                         const std::string& title) {
  const int k = m.num_categories();
  const bool none = m.has_no_answers();
  const int cols = k + (none ? 1 : 0);
  const int cell = 56, left = 70, top = 60;
  const int width = left + cols * cell + 20, height = top + k * cell + 50;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width
    << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << width / 2
    << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" << Escape(title)
    << "</text>\n"
    << "<text x=\"" << left + cols * cell / 2 << "\" y=\"" << top - 26
    << "\" text-anchor=\"middle\">predicted</text>\n"
    << "<text x=\"16\" y=\"" << top + k * cell / 2
    << "\" text-anchor=\"middle\" transform=\"rotate(-90 16 "
    << top + k * cell / 2 << ")\">true category</text>\n";
  for (int c = 0; c < cols; ++c) {
    const std::string name = c < k ? categories.abbrev(c) : "none";
    s << "<text x=\"" << left + c * cell + cell / 2 << "\" y=\"" << top - 8
      << "\" text-anchor=\"middle\">" << Escape(name) << "</text>\n";
  }
  for (int t = 0; t < k; ++t) {
    s << "<text x=\"" << left - 8 << "\" y=\"" << top + t * cell + cell / 2 + 4
      << "\" text-anchor=\"end\">" << Escape(categories.abbrev(t)) << " ("
      << m.row_total(t) << ")</text>\n";
    for (int c = 0; c < cols; ++c) {
      const double p = c < k ? m.Percent(t, c) : m.NoAnswerPercent(t);
      s << "<rect x=\"" << left + c * cell << "\" y=\"" << top + t * cell
        << "\" width=\"" << cell << "\" height=\"" << cell << "\" fill=\""
        << Blue(p / 100.0) << "\" stroke=\"#999\" stroke-width=\"0.5\"/>\n"
        << "<text x=\"" << left + c * cell + cell / 2 << "\" y=\""
        << top + t * cell + cell / 2 + 4 << "\" text-anchor=\"middle\" fill=\""
        << (p > 55 ? "white" : "black") << "\">" << Fmt(p, 1) << "</text>\n";
    }
  }
  auto measures = ComputeMeasures(m);
  if (measures.ok()) {
    s << "<text x=\"" << left << "\" y=\"" << top + k * cell + 30 << "\">Msr "
      << Fmt(measures->msr, 2) << " %   Acc " << Fmt(measures->acc, 2)
      << " %   Std " << Fmt(measures->std, 2) << " %   (" << m.total()
      << " rooms)</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

std::string WeightSweepSvg(const std::vector<WeightPoint>& sweep,
                           const std::vector<double>& marks,
                           const std::string& title) {
  const int left = 60, top = 40, w = 520, h = 300;
  const int width = left + w + 150, height = top + h + 60;
  double lo = 100, hi = 0;
  for (const auto& p : sweep) {
    lo = std::min({lo, p.measures.msr, p.measures.acc});
    hi = std::max({hi, p.measures.msr, p.measures.acc});
  }
  lo = std::max(0.0, std::floor(lo / 10) * 10);
  hi = std::min(100.0, std::ceil(hi / 10) * 10);
  if (hi <= lo) hi = lo + 10;
  auto x = [&](double v) { return left + v * w; };
  auto y = [&](double v) { return top + h - (v - lo) / (hi - lo) * h; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width
    << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << left + w / 2
    << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" << Escape(title)
    << "</text>\n"
    << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << w
    << "\" height=\"" << h << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double v = lo; v <= hi + 1e-9; v += 10) {
    s << "<line x1=\"" << left << "\" x2=\"" << left + w << "\" y1=\"" << y(v)
      << "\" y2=\"" << y(v) << "\" stroke=\"#ddd\"/><text x=\"" << left - 6
      << "\" y=\"" << y(v) + 4 << "\" text-anchor=\"end\">" << Fmt(v, 0)
      << "</text>\n";
  }
  for (int i = 0; i <= 10; ++i) {
    const double v = i / 10.0;
    s << "<text x=\"" << x(v) << "\" y=\"" << top + h + 16
      << "\" text-anchor=\"middle\">" << Fmt(v, 1) << "</text>\n";
  }
  s << "<text x=\"" << left + w / 2 << "\" y=\"" << top + h + 36
    << "\" text-anchor=\"middle\">laser weight w (0 = vision only, 1 = laser "
       "only)</text>\n"
    << "<text x=\"14\" y=\"" << top + h / 2 << "\" transform=\"rotate(-90 14 "
    << top + h / 2 << ")\" text-anchor=\"middle\">%</text>\n";
  for (double m : marks) {
    s << "<line x1=\"" << x(m) << "\" x2=\"" << x(m) << "\" y1=\"" << top
      << "\" y2=\"" << top + h
      << "\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>\n";
  }
  auto polyline = [&](bool msr, const char* colour) {
    s << "<polyline fill=\"none\" stroke=\"" << colour
      << "\" stroke-width=\"1.8\" points=\"";
    for (const auto& p : sweep) {
      s << Fmt(x(p.w), 1) << ","
        << Fmt(y(msr ? p.measures.msr : p.measures.acc), 1) << " ";
    }
    s << "\"/>\n";
  };
  polyline(true, "#c0392b");
  polyline(false, "#2471a3");
  s << "<line x1=\"" << left + w + 15 << "\" x2=\"" << left + w + 40
    << "\" y1=\"" << top + 15 << "\" y2=\"" << top + 15
    << "\" stroke=\"#c0392b\" stroke-width=\"2\"/><text x=\"" << left + w + 45
    << "\" y=\"" << top + 19 << "\">Msr</text>\n"
    << "<line x1=\"" << left + w + 15 << "\" x2=\"" << left + w + 40
    << "\" y1=\"" << top + 35 << "\" y2=\"" << top + 35
    << "\" stroke=\"#2471a3\" stroke-width=\"2\"/><text x=\"" << left + w + 45
    << "\" y=\"" << top + 39 << "\">Acc</text>\n"
    << "</svg>\n";
  return s.str();
}

std::string BoxPlotSvg(const std::vector<BoxSeries>& series,
                       const std::string& title, const std::string& y_label) {
  const int left = 60, top = 40, box = 90, gap = 50, h = 300;
  const int w = static_cast<int>(series.size()) * (box + gap) + gap;
  const int width = left + w + 20, height = top + h + 50;
  auto y = [&](double v) { return top + h - std::clamp(v, 0.0, 1.0) * h; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width
    << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << left + w / 2
    << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" << Escape(title)
    << "</text>\n"
    << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << w
    << "\" height=\"" << h << "\" fill=\"none\" stroke=\"black\"/>\n"
    << "<text x=\"14\" y=\"" << top + h / 2 << "\" transform=\"rotate(-90 14 "
    << top + h / 2 << ")\" text-anchor=\"middle\">" << Escape(y_label)
    << "</text>\n";
  for (int i = 0; i <= 10; ++i) {
    const double v = i / 10.0;
    s << "<line x1=\"" << left << "\" x2=\"" << left + w << "\" y1=\"" << y(v)
      << "\" y2=\"" << y(v) << "\" stroke=\"#eee\"/><text x=\"" << left - 6
      << "\" y=\"" << y(v) + 4 << "\" text-anchor=\"end\">" << Fmt(v, 1)
      << "</text>\n";
  }
  for (size_t i = 0; i < series.size(); ++i) {
    const int x0 = left + gap + static_cast<int>(i) * (box + gap);
    const int xc = x0 + box / 2;
    s << "<text x=\"" << xc << "\" y=\"" << top + h + 18
      << "\" text-anchor=\"middle\">" << Escape(series[i].name) << " ("
      << series[i].values.size() << ")</text>\n";
    const auto& v = series[i].values;
    if (v.empty()) continue;
    const double q1 = Quantile(v, 0.25), med = Quantile(v, 0.5),
                 q3 = Quantile(v, 0.75);
    const double iqr = q3 - q1;
    double wlo = q3, whi = q1, mean = 0;
    for (double x : v) {
      if (x >= q1 - 1.5 * iqr) wlo = std::min(wlo, x);
      if (x <= q3 + 1.5 * iqr) whi = std::max(whi, x);
      mean += x / static_cast<double>(v.size());
    }
    s << "<line x1=\"" << xc << "\" x2=\"" << xc << "\" y1=\"" << y(whi)
      << "\" y2=\"" << y(q3) << "\" stroke=\"black\"/><line x1=\"" << xc
      << "\" x2=\"" << xc << "\" y1=\"" << y(q1) << "\" y2=\"" << y(wlo)
      << "\" stroke=\"black\"/>\n"
      << "<line x1=\"" << xc - box / 4 << "\" x2=\"" << xc + box / 4
      << "\" y1=\"" << y(whi) << "\" y2=\"" << y(whi)
      << "\" stroke=\"black\"/><line x1=\"" << xc - box / 4 << "\" x2=\""
      << xc + box / 4 << "\" y1=\"" << y(wlo) << "\" y2=\"" << y(wlo)
      << "\" stroke=\"black\"/>\n"
      << "<rect x=\"" << x0 << "\" y=\"" << y(q3) << "\" width=\"" << box
      << "\" height=\"" << std::max(1.0, y(q1) - y(q3))
      << "\" fill=\"#aed6f1\" stroke=\"black\"/>\n"
      << "<line x1=\"" << x0 << "\" x2=\"" << x0 + box << "\" y1=\"" << y(med)
      << "\" y2=\"" << y(med) << "\" stroke=\"#c0392b\" stroke-width=\"2\"/>\n"
      << "<text x=\"" << xc << "\" y=\"" << y(mean) + 4
      << "\" text-anchor=\"middle\" font-size=\"14\">×</text>\n";
    for (double x : v) {
      if (x < wlo || x > whi) {
        s << "<circle cx=\"" << xc << "\" cy=\"" << y(x)
          << "\" r=\"2.5\" fill=\"none\" stroke=\"black\"/>\n";
      }
    }
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace roomcat::eval
