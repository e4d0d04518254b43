# Laser-only baselines of paper Table 4 (issue 8): Mozos-style AdaBoost and
# HoC + linear SVM, behind RoomClassifier for the evaluation harness.
roomcat_core_library(roomcat_core_baselines
  SOURCES
    hoc_descriptor.cc
    hoc_svm.cc
    ml_util.cc
    mozos_adaboost.cc
    room_classifier.cc
    scan_features.cc
    training_set.cc
  DEPS
    roomcat_core_categorize
    roomcat_core_common
    roomcat_core_laser
    roomcat_core_sensor
    ${OpenCV_LIBS}
)
