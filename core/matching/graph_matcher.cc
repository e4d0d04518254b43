#include "core/matching/graph_matcher.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/lmvg/lmvg_hash.h"

namespace roomcat::matching {
namespace {

Status CheckGraph(const lmvg::Graph& g, const char* which) {
  for (int i = 0; i < g.size(); ++i) {
    const lmvg::Node& n = g.node(i);
    const std::string where = std::string(which) + " node " + std::to_string(i);
    if (!std::isfinite(n.eta))
      return InvalidArgumentError(where + ": eta is not finite");
    if (!n.position.allFinite())
      return InvalidArgumentError(where + ": position is not finite");
    if (!n.normal.allFinite() || !(n.normal.norm() > 0)) {
      return InvalidArgumentError(where +
                                  ": normal is not a finite non-zero vector");
    }
  }
  return Status::Ok();
}

}  // namespace

double NormalizePsi(double score, int n1, int n2, PsiNormalization mode) {
  if (n1 <= 0 || n2 <= 0) return 0.0;
  double norm = 0.0;
  switch (mode) {
    case PsiNormalization::kProduct:
      norm = static_cast<double>(n1) * static_cast<double>(n2);
      break;
    case PsiNormalization::kMinSquared: {
      const double m = static_cast<double>(std::min(n1, n2));
      norm = m * m;
      break;
    }
  }
  if (!(norm > 0)) return 0.0;
  return std::clamp(score / norm, 0.0, 1.0);
}

Result<MatchResult> GraphMatcher::Match(const lmvg::Graph& g1,
                                        const lmvg::Graph& g2) const {
  RC_RETURN_IF_ERROR(CheckGraph(g1, "g1"));
  RC_RETURN_IF_ERROR(CheckGraph(g2, "g2"));
  MatchResult result;
  if (g1.empty() || g2.empty()) return result;

  // Canonical order makes ψ exactly symmetric: the same ordered problem is
  // solved whichever way round the caller passes the graphs.
  bool swap = g1.size() > g2.size();
  if (g1.size() == g2.size())
    swap = lmvg::ContentHash(g1) > lmvg::ContentHash(g2);
  const lmvg::Graph& a = swap ? g2 : g1;
  const lmvg::Graph& b = swap ? g1 : g2;

  const AffinityModel model(a, b, options_);
  RC_ASSIGN_OR_RETURN(result, MatchOrdered(model));
  result.score = model.Score(result.assignment);
  result.psi = NormalizePsi(result.score, a.size(), b.size(),
                            options_.psi_normalization);
  if (swap) {
    for (auto& [i, j] : result.assignment) std::swap(i, j);
  }
  std::sort(result.assignment.begin(), result.assignment.end());
  return result;
}

}  // namespace roomcat::matching
