# Pages in headless Chromium (Debian's /usr/bin/chromium through puppeteer-core; npm ci by
# tools/setup-node-tools). run_check.sh skips (77) without node or the modules, and fails
# instead under CI=true; so does a missing chromium (open_page.mjs).
add_test(NAME history_report_browser
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_check.sh check_report.mjs
    --report $<TARGET_FILE:catenary-report>
    --history ${CMAKE_BINARY_DIR}/tests/history/drift/history.db
    --replay ${CMAKE_BINARY_DIR}/tests/history/drift/replay.jsonl
    --source ${PROJECT_SOURCE_DIR}
    --out ${CMAKE_CURRENT_BINARY_DIR}/report)
set_tests_properties(history_report_browser PROPERTIES
  FIXTURES_REQUIRED history_drift_db SKIP_RETURN_CODE 77 TIMEOUT 180)
