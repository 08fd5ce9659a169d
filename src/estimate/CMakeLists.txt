# Live estimators of the numerical core: samples and their event times in, estimates out.
# No I/O, no clock, no logging, no JSON.
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

add_library(catenary_estimate
  amplitude_spectrum.cc
  end_stop_detector.cc
  pressure_bins.cc
  fallback_state.cc
  groove_rotation.cc
  harmonic_estimator.cc
  load_state.cc
  modal_state.cc
  rotation_tracker.cc
  sample_window.cc
  tension_estimator.cc
  trip_detector.cc)
add_library(catenary::estimate ALIAS catenary_estimate)
target_include_directories(catenary_estimate PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_estimate
  PUBLIC catenary::model Eigen3::Eigen
  PRIVATE PkgConfig::FFTW3 catenary_warnings)
target_compile_features(catenary_estimate PUBLIC cxx_std_20)
