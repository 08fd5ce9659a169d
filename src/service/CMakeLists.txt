# The monitoring pipeline: the estimator set, the alarm evaluator, the prediction scheduler
# and the predictor, wired by a thin Monitor; and direct replay of a recorded log through it.
# It must not: open sockets, read a clock, log, or know a topic string or payload shape (the
# wire format's); replay alone reads and writes the files it is given.
add_library(catenary_service
  alarm_evaluator.cc
  command_check.cc
  estimator_set.cc
  monitor.cc
  prediction.cc
  prediction_scheduler.cc
  predictor.cc
  replay.cc
  window_inputs.cc)
add_library(catenary::service ALIAS catenary_service)
target_include_directories(catenary_service PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_service
  PUBLIC catenary::model catenary::config catenary::estimate catenary::ingest catenary::wire
         catenary::alarm Threads::Threads
  PRIVATE fmt::fmt catenary_warnings)
