# The Sparkplug B area: unit tests of the pure code, and cross-checks against an independent
# codec (the npm package sparkplug-payload, run by node: spb.js). Under CI=true a missing node
# or package fails those tests; elsewhere they are skipped with the reason.
catenary_test(sparkplug_tests
  SOURCES
    config_test.cc
    edge_node_test.cc
    gateway_input_test.cc
    metric_tree_test.cc
    payload_test.cc
    topic_test.cc
    cross_check_test.cc
    node_tool.cc
  LIBS catenary::sparkplug catenary::wire catenary_test_broker)
target_compile_definitions(sparkplug_tests PRIVATE
  CATENARY_SPB_TOOL="${CMAKE_CURRENT_SOURCE_DIR}/spb.js")

# catenaryd's edge node against a real mosquitto, decoded by sparkplug-payload (the built
# binary as a child process). Under CI=true a missing broker, node or package fails.
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()
catenary_test(sparkplug_daemon_tests
  SOURCES daemon_edge_node_test.cc daemon_gateway_test.cc node_tool.cc
  LIBS catenary_test_broker nlohmann_json::nlohmann_json)
target_compile_definitions(sparkplug_daemon_tests PRIVATE
  CATENARYD_BINARY="$<TARGET_FILE:catenaryd>" CATENARY_SPB_TOOL="${CMAKE_CURRENT_SOURCE_DIR}/spb.js")
add_dependencies(sparkplug_daemon_tests catenaryd)
