# Vision parts (SPEC §8): image intake, selective-search proposals, region
# filters, feature extractors (OpenCV dnn + a built-in descriptor), vision
# affinity and per-image / per-room soft voting (SPEC §10).
roomcat_core_library(roomcat_core_vision
  SOURCES
    builtin_descriptor.cc
    color_convert.cc
    dnn_feature_extractor.cc
    feature_extractor.cc
    image_intake.cc
    region_filter.cc
    selective_search.cc
    vision_affinity.cc
    vision_parts.cc
    vision_proto.cc
    vision_voting.cc
  DEPS
    roomcat_core_common
    Eigen3::Eigen
    ${OpenCV_LIBS}
    roomcat_proto_msgs
)
