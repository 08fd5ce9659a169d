# catenary-synth: a recorded log synthesized from a scenario (docs/scenarios.md).
add_executable(catenary-synth main.cc)
target_link_libraries(catenary-synth PRIVATE catenary_version catenary::synth CLI11::CLI11 catenary_warnings)
install(TARGETS catenary-synth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
