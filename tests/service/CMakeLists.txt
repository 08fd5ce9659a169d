catenary_test(service_tests
  SOURCES alarm_evaluator_test.cc command_check_test.cc estimator_set_test.cc monitor_test.cc prediction_scheduler_test.cc
          prediction_test.cc safety_alarms_test.cc scenario_replay_test.cc advisory_test.cc
          monitor_reload_test.cc predictor_watch_test.cc
  LIBS catenary::service catenary::synth)
