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
