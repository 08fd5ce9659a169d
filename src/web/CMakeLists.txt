# The engineer's page (docs/web.md). Two targets:
#  - catenary_web_views: the page's derived views (resonance map, amplitude curve), pure
#    computation over the model: no I/O, no clock;
#  - catenary_web: the adapter: the live store of what catenaryd publishes, users and sessions
#    (libcrypt), the HTTP server (Debian's cpp-httplib) and the MQTT session. It reads
#    catenaryd's configuration with catenaryd's reader (and its broker options) and never
#    links the daemon or the pipeline.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBCRYPT REQUIRED IMPORTED_TARGET libxcrypt)
find_package(spdlog REQUIRED)

add_library(catenary_web_views amplitude_curve.cc resonance_view.cc)
add_library(catenary::web_views ALIAS catenary_web_views)
target_include_directories(catenary_web_views PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_web_views PUBLIC catenary::model PRIVATE catenary_warnings)
target_compile_features(catenary_web_views PUBLIC cxx_std_20)

# Where `cmake --install` puts the page's files (web/), the default of /web/static_dir.
set(CATENARY_WEB_STATIC_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/catenary-web")
add_library(catenary_web
  auth.cc
  curve_worker.cc
  live_store.cc
  page_views.cc
  trip_history.cc
  web_config.cc
  web_service.cc)
add_library(catenary::web ALIAS catenary_web)
target_include_directories(catenary_web PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_web
  PUBLIC catenary::web_views catenary::config catenary::history catenary::broker_options catenary::mqtt catenary::alarm catenary::json
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::HTTPLIB PkgConfig::LIBCRYPT spdlog::spdlog catenary_warnings)
target_compile_definitions(catenary_web PRIVATE
  CATENARY_VERSION="${CATENARY_VERSION}"
  CATENARY_WEB_STATIC_DIR="${CMAKE_INSTALL_PREFIX}/${CATENARY_WEB_STATIC_INSTALL_DIR}")
target_compile_features(catenary_web PUBLIC cxx_std_20)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/ DESTINATION ${CATENARY_WEB_STATIC_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.html" PATTERN "*.js" PATTERN "*.css" PATTERN "*.svg")
