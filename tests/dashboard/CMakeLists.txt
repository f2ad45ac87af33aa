# The dashboard in a real browser (issue 6): dashboard_browser_test.cpp starts the real
# springtuned (and, for dispatch, springtune-sim-arm) and runs a node scenario of scenarios/
# per test, which drives headless /usr/bin/chromium through playwright-core (from the
# dashboard's npm packages). Screenshots go to ${CMAKE_CURRENT_BINARY_DIR}/artifacts. Needs
# node, Chromium and `npm ci` in server/dashboard (scripts/setup.sh); without them the tests
# fail, saying so.
springtune_add_test(dashboard_browser_test SOURCES dashboard_browser_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_include_directories(dashboard_browser_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/server
  ${PROJECT_SOURCE_DIR}/tests/drivers)
target_compile_definitions(dashboard_browser_test PRIVATE
  SPRINGTUNED="$<TARGET_FILE:springtuned>"
  SPRINGTUNE_SIM_ARM="$<TARGET_FILE:springtune-sim-arm>"
  DASHBOARD_DIR="${PROJECT_BINARY_DIR}/server/dashboard"
  SCENARIO_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/scenario.mjs"
  PLAYWRIGHT_PATH="${PROJECT_SOURCE_DIR}/server/dashboard/node_modules"
  ARTIFACTS_DIR="${PROJECT_BINARY_DIR}/tests/dashboard/artifacts")
add_dependencies(dashboard_browser_test springtuned springtune-worker springtune-sim-arm)
if(TARGET dashboard)
  add_dependencies(dashboard_browser_test dashboard)
endif()
