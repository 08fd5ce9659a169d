catenary_test(service_tests
  SOURCES daemon_config_test.cc monitor_test.cc prediction_test.cc scenario_replay_test.cc
  LIBS catenary::service catenary::synth)
