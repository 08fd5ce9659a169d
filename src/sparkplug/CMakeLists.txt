# Sparkplug B 3.0: the payload codec, the topic namespace, the metric tree of the native
# messages, the edge node session and the gateway input. Pure: no sockets, no clock, no
# files; the daemon gives it messages and times and publishes what it returns.
find_package(Protobuf REQUIRED)

# The payload's protobuf classes, generated at build time from our payload.proto (lite
# runtime: no descriptors or reflection are needed). Generated code is not held to the
# project's warnings; its directory is a SYSTEM include for the same reason.
add_library(catenary_sparkplug_proto STATIC payload.proto)
protobuf_generate(TARGET catenary_sparkplug_proto LANGUAGE cpp
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(catenary_sparkplug_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(catenary_sparkplug_proto PUBLIC protobuf::libprotobuf-lite)
set_target_properties(catenary_sparkplug_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(catenary_sparkplug
  config.cc
  edge_node.cc
  gateway_input.cc
  metric_tree.cc
  payload.cc
  topic.cc)
add_library(catenary::sparkplug ALIAS catenary_sparkplug)
target_include_directories(catenary_sparkplug PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_sparkplug
  PUBLIC catenary::ingest catenary::alarm catenary::wire catenary::json nlohmann_json::nlohmann_json
  PRIVATE catenary_sparkplug_proto catenary_warnings)
target_compile_features(catenary_sparkplug PUBLIC cxx_std_20)
