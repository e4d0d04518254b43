#include "core/laser/vocabulary_proto.h"

#include <fstream>
#include <sstream>

namespace roomcat::laser {
namespace {

v1::CompositionType TypeToProto(const CompositionType& t) {
  v1::CompositionType p;
  p.set_layer(t.layer);
  p.set_id(t.id);
  p.set_central_type(t.central_type);
  p.set_left_type(t.left_type);
  p.set_right_type(t.right_type);
  p.set_left_bend(t.left_bend);
  p.set_right_bend(t.right_bend);
  p.set_count(t.count);
  p.set_orientation_bin(t.orientation_bin);
  p.set_central_curl(t.central_curl);
  p.set_left_curl(t.left_curl);
  p.set_right_curl(t.right_curl);
  for (std::size_t k = 0; k < t.shape_midpoints.size(); ++k) {
    v1::ShapeFragment* s = p.add_shape();
    s->set_x(t.shape_midpoints[k].x());
    s->set_y(t.shape_midpoints[k].y());
    s->set_dx(t.shape_directions[k].x());
    s->set_dy(t.shape_directions[k].y());
  }
  return p;
}

Result<CompositionType> TypeFromProto(const v1::CompositionType& p, int bins) {
  CompositionType t;
  t.layer = p.layer();
  t.id = p.id();
  t.central_type = p.central_type();
  t.left_type = p.left_type();
  t.right_type = p.right_type();
  t.left_bend = p.left_bend();
  t.right_bend = p.right_bend();
  t.count = p.count();
  t.orientation_bin = p.orientation_bin();
  t.central_curl = p.central_curl();
  t.left_curl = p.left_curl();
  t.right_curl = p.right_curl();
  if (t.orientation_bin < 0 || t.orientation_bin >= bins || t.count < 0) {
    return InvalidArgumentError("vocabulary: type " + std::to_string(t.id) +
                                ": orientation_bin or count out of range");
  }
  for (const v1::ShapeFragment& s : p.shape()) {
    const Eigen::Vector2d m(s.x(), s.y()), d(s.dx(), s.dy());
    if (!m.allFinite() || !d.allFinite()) {
      return InvalidArgumentError("vocabulary: type " + std::to_string(t.id) +
                                  ": shape has a non-finite number");
    }
    t.shape_midpoints.push_back(m);
    t.shape_directions.push_back(d);
  }
  return t;
}

}  // namespace

v1::PartVocabulary ToProto(const Vocabulary& v) {
  v1::PartVocabulary p;
  p.set_format_version(kVocabularyFormatVersion);
  const VocabularyOptions& o = v.options();
  v1::VocabularyParams* q = p.mutable_params();
  q->mutable_layer1()->set_chain_break_jump(o.layer1.chain_break_jump);
  q->mutable_layer1()->set_fragment_length(o.layer1.fragment_length);
  q->mutable_layer1()->set_min_points_per_fragment(
      o.layer1.min_points_per_fragment);
  q->mutable_layer1()->set_orientation_bins(o.layer1.orientation_bins);
  q->mutable_layer1()->set_fit_support(o.layer1.fit_support);
  q->mutable_layer1()->set_max_gap_beams(o.layer1.max_gap_beams);
  q->mutable_layer1()->set_resample(o.layer1.resample);
  q->mutable_layer1()->set_canonical_beams(o.layer1.canonical_beams);
  q->mutable_layer1()->set_canonical_angle_increment(
      o.layer1.canonical_angle_increment);
  q->mutable_layer1()->set_canonical_range_max(o.layer1.canonical_range_max);
  q->set_layer2_types(o.layer2_types);
  q->set_layer3_types(o.layer3_types);
  q->set_layer2_radius(o.layer2_radius);
  q->set_layer3_neighbour_offset(o.layer3_neighbour_offset);
  q->set_layer3_radius(o.layer3_radius);
  q->set_layer3_stride(o.layer3_stride);
  q->set_angle_bin(o.angle_bin);
  q->set_merge_tolerance(o.merge_tolerance);
  q->set_match_tolerance(o.match_tolerance);
  for (const auto& t : v.layer2()) *p.add_layer2() = TypeToProto(t);
  for (const auto& t : v.layer3()) *p.add_layer3() = TypeToProto(t);
  return p;
}

Result<Vocabulary> FromProto(const v1::PartVocabulary& p) {
  if (p.format_version() != kVocabularyFormatVersion) {
    return InvalidArgumentError("vocabulary: format_version " +
                                std::to_string(p.format_version()) +
                                " is not supported (want " +
                                std::to_string(kVocabularyFormatVersion) + ")");
  }
  VocabularyOptions o;
  const v1::VocabularyParams& q = p.params();
  o.layer1.chain_break_jump = q.layer1().chain_break_jump();
  o.layer1.fragment_length = q.layer1().fragment_length();
  o.layer1.min_points_per_fragment = q.layer1().min_points_per_fragment();
  o.layer1.orientation_bins = q.layer1().orientation_bins();
  o.layer1.fit_support = q.layer1().fit_support();
  if (q.layer1().has_max_gap_beams())
    o.layer1.max_gap_beams = q.layer1().max_gap_beams();
  if (q.layer1().has_resample()) o.layer1.resample = q.layer1().resample();
  if (q.layer1().has_canonical_beams())
    o.layer1.canonical_beams = q.layer1().canonical_beams();
  if (q.layer1().has_canonical_angle_increment())
    o.layer1.canonical_angle_increment = q.layer1().canonical_angle_increment();
  if (q.layer1().has_canonical_range_max())
    o.layer1.canonical_range_max = q.layer1().canonical_range_max();
  o.layer2_types = q.layer2_types();
  o.layer3_types = q.layer3_types();
  o.layer2_radius = q.layer2_radius();
  o.layer3_neighbour_offset = q.layer3_neighbour_offset();
  o.layer3_radius = q.layer3_radius();
  o.layer3_stride = q.layer3_stride();
  o.angle_bin = q.angle_bin();
  o.merge_tolerance = q.merge_tolerance();
  o.match_tolerance = q.match_tolerance();
  RC_RETURN_IF_ERROR(o.Validate().WithContext("vocabulary params"));
  std::vector<CompositionType> l2, l3;
  for (const auto& t : p.layer2()) {
    RC_ASSIGN_OR_RETURN(CompositionType c,
                        TypeFromProto(t, o.layer1.orientation_bins));
    l2.push_back(std::move(c));
  }
  for (const auto& t : p.layer3()) {
    RC_ASSIGN_OR_RETURN(CompositionType c,
                        TypeFromProto(t, o.layer1.orientation_bins));
    l3.push_back(std::move(c));
  }
  return Vocabulary::FromTypes(o, std::move(l2), std::move(l3));
}

std::string SerializeVocabulary(const Vocabulary& vocabulary) {
  return ToProto(vocabulary).SerializeAsString();
}

Result<Vocabulary> ParseVocabulary(const std::string& bytes) {
  v1::PartVocabulary p;
  if (!p.ParseFromString(bytes)) {
    return InvalidArgumentError(
        "vocabulary: bytes are not a roomcat.v1.PartVocabulary");
  }
  return FromProto(p);
}

Status SaveVocabulary(const Vocabulary& vocabulary,
                      const std::filesystem::path& path) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f)
    return InvalidArgumentError("vocabulary: cannot open " + path.string() +
                                " for writing");
  f << SerializeVocabulary(vocabulary);
  f.close();
  if (!f) return DataLossError("vocabulary: failed writing " + path.string());
  return Status::Ok();
}

Result<Vocabulary> LoadVocabulary(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFoundError("vocabulary: cannot open " + path.string());
  std::ostringstream ss;
  ss << f.rdbuf();
  auto v = ParseVocabulary(ss.str());
  if (!v.ok()) return v.status().WithContext(path.string());
  return v;
}

}  // namespace roomcat::laser
