# The numerical core: no I/O, links Eigen and nothing else.
add_library(catenary_model
  model/band_samples.cc
  model/cruise_response.cc
  model/excitation.cc
  model/fast_trip.cc
  model/galerkin.cc
  model/gyroscopic_modes.cc
  model/natural_frequencies.cc
  model/newmark.cc
  model/ramp_response.cc
  model/resonance.cc
  model/resonance_curve.cc
  model/simulation.cc
  model/spectrum_peak.cc
  model/speed_envelope.cc
  model/speed_profile.cc
  model/tension.cc)
add_library(catenary::model ALIAS catenary_model)
target_include_directories(catenary_model PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_model PUBLIC Eigen3::Eigen PRIVATE catenary_warnings)
target_compile_features(catenary_model PUBLIC cxx_std_20)

# JSON helpers shared by every adapter that reads documented JSON (hoist files, ...).
add_library(catenary_json json/reader.cc json/text.cc)
add_library(catenary::json ALIAS catenary_json)
target_include_directories(catenary_json PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_json PUBLIC nlohmann_json::nlohmann_json PRIVATE catenary_warnings)

# Configuration files -> plain structs: the hoist file, and catenaryd's configuration (the
# broker section as written, the monitor section the pipeline takes). It must not: connect,
# open anything but the files it reads, or hold an adapter's options (the daemon turns the
# broker section into the MQTT client's).
add_library(catenary_config config/daemon_config.cc config/hoist_file.cc)
add_library(catenary::config ALIAS catenary_config)
target_link_libraries(catenary_config
  PUBLIC catenary::model catenary::json catenary::estimate catenary::ingest catenary::wire catenary::alarm
         catenary::sparkplug
  PRIVATE catenary_warnings)

# Further areas, each with its own CMakeLists.txt.
foreach(area estimate ingest alarm wire mqtt service synth daemon web sparkplug history)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
