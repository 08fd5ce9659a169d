# Ingestion core: per-channel event-time buffers, unit conversion, sensor health. No I/O, no
# clock, no JSON, no topics (the wire format routes topics to channels).
add_library(catenary_ingest
  channel.cc
  channel_buffer.cc
  health.cc
  ingestor.cc
  rejection.cc)
add_library(catenary::ingest ALIAS catenary_ingest)
target_include_directories(catenary_ingest PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_ingest PRIVATE fmt::fmt catenary_warnings)
target_compile_features(catenary_ingest PUBLIC cxx_std_20)
