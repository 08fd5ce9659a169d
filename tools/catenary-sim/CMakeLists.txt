# catenary-sim: the model for design studies (docs/catenary-sim.md). A thin main over
# catenary::config and catenary::model; one file per subcommand.
# gnuplot-iostream.h includes boost/filesystem.hpp (its temporary files) and needs the
# library at link time, besides Boost::iostreams.
find_package(Boost REQUIRED COMPONENTS iostreams filesystem)

add_executable(catenary-sim
  curve.cc
  envelope.cc
  main.cc
  modes.cc
  options.cc
  output.cc
  plot.cc
  sweep.cc
  trip.cc)
target_link_libraries(catenary-sim PRIVATE catenary_version
  catenary::config catenary::model
  CLI11::CLI11 nlohmann_json::nlohmann_json Boost::iostreams Boost::filesystem Threads::Threads
  catenary_warnings)
install(TARGETS catenary-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
