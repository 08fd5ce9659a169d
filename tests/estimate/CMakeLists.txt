catenary_test(estimate_tests
  SOURCES
    amplitude_spectrum_test.cc
    end_stop_detector_test.cc
    fallback_state_test.cc
    harmonic_estimator_test.cc
    modal_state_test.cc
    rotation_tracker_test.cc
    sample_bounds_test.cc
    tension_estimator_test.cc
    trip_detector_test.cc
  LIBS catenary::estimate nlohmann_json::nlohmann_json)
