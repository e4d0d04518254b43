#ifndef ROOMCAT_TESTS_SERVER_SERVER_TESTING_H_
#define ROOMCAT_TESTS_SERVER_SERVER_TESTING_H_

// Small helpers the service tests share.

#include <string>

#include <gtest/gtest.h>

#include "core/vision/feature_extractor.h"
#include "roomcat/v1/dictionary.pb.h"
#include "roomcat/v1/session.pb.h"
#include "storage/dictionary_store.h"

namespace roomcat::servertest {

// A vision-only dictionary in the built-in descriptor's feature space, so a
// server can activate it (exemplars >= 3 gives every category one). `salt`
// makes different content (a different version) of the same size.
inline std::string DictionaryBytes(int exemplars, int salt = 0) {
  auto extractor = vision::CreateFeatureExtractor({});
  EXPECT_TRUE(extractor.ok());
  v1::Dictionary d;
  for (const char* name : {"living_room", "corridor", "bathroom"}) {
    d.add_categories()->set_name(name);
  }
  for (int i = 0; i < exemplars; ++i) {
    auto* e = d.add_vision_exemplars();
    e->set_category(i % 3);
    for (int k = 0; k < (*extractor)->dimension(); ++k) {
      e->add_feature(static_cast<float>((i * 7 + k + salt) % 13) / 13.0f);
    }
  }
  d.set_feature_extractor((*extractor)->name());
  d.set_vision_temperature(0.1);
  d.set_laser_weight(0.88);
  return storage::SerializeDictionary(d);
}

// A labelled session of `scans` consistent 181-beam scans 0.1 s apart (at most 10).
inline v1::RecordedSession LabelledSession(const std::string& robot, const std::string& id,
                                           const std::string& category, int scans = 3) {
  v1::RecordedSession s;
  s.mutable_start()->set_robot_id(robot);
  s.mutable_start()->set_session_id(id);
  s.mutable_start()->set_category(category);
  for (int i = 0; i < scans; ++i) {
    auto* scan = s.add_scans();
    scan->mutable_header()->mutable_stamp()->set_sec(1);
    scan->mutable_header()->mutable_stamp()->set_nanosec(100000000u * static_cast<uint32_t>(i));
    scan->set_angle_min(-1.5f);
    scan->set_angle_increment(3.0f / 180);
    scan->set_angle_max(scan->angle_min() + 180 * scan->angle_increment());
    scan->set_range_min(0.02f);
    scan->set_range_max(5.6f);
    for (int b = 0; b <= 180; ++b) scan->add_ranges(2.0f + 0.001f * b);
  }
  return s;
}

}  // namespace roomcat::servertest

#endif  // ROOMCAT_TESTS_SERVER_SERVER_TESTING_H_
