# What the broker tools share: the broker options (CLI -> mqtt::Options), the command-line
# parse and the --topic check. Through catenary::mqtt only: no tool includes mosquitto.h.
add_library(catenary_tools_common STATIC broker_options.cc cli.cc)
target_include_directories(catenary_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(catenary_tools_common PUBLIC catenary::mqtt CLI11::CLI11
                      PRIVATE catenary_warnings)
target_compile_features(catenary_tools_common PUBLIC cxx_std_20)
