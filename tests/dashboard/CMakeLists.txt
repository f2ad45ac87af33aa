# The dashboard's task model (server/dashboard/src/assets/task_model.js, pure) under node's own
# test runner, on the node the browser tests run (node on PATH, else /usr/bin, /usr/local/bin).
find_program(SPRINGTUNE_NODE_EXECUTABLE node PATHS /usr/bin /usr/local/bin
  DOC "the node that runs the dashboard's node tests")
if(SPRINGTUNE_NODE_EXECUTABLE)
  add_test(NAME dashboard_task_model
    COMMAND ${SPRINGTUNE_NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/task_model.test.mjs)
else()
  add_test(NAME dashboard_task_model COMMAND ${CMAKE_COMMAND} -E echo
    "dashboard_task_model needs node (scripts/setup.sh installs it), and none was found")
  set_tests_properties(dashboard_task_model PROPERTIES WILL_FAIL TRUE)
endif()
set_tests_properties(dashboard_task_model PROPERTIES TIMEOUT 60)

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

# The same scenarios on Debian 12's own Node.js 18 (issue 12), the node scripts/setup.sh installs
# on a fresh machine, even where the machine's node is another: build/tests/dashboard/debian-node
# runs tests/dashboard/debian-node.sh, which runs the machine's node when it is Debian's, else the
# one `scripts/setup.sh test` unpacked in build/debian-node; the scenarios fail unless they ran
# on Node.js 18.
set(SPRINGTUNE_DEBIAN_NODE_DIR "${PROJECT_BINARY_DIR}/debian-node" CACHE PATH
  "where scripts/setup.sh test unpacks Debian's Node.js 18 for the dashboard_debian_node18 tests")
set(debian_node_script "${CMAKE_CURRENT_SOURCE_DIR}/debian-node.sh")
configure_file(debian-node.in "${CMAKE_CURRENT_BINARY_DIR}/debian-node" @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
  WORLD_READ WORLD_EXECUTE)
gtest_discover_tests(dashboard_browser_test TEST_PREFIX "dashboard_debian_node18."
  DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 ENVIRONMENT "SPRINGTUNE_NODE=${CMAKE_CURRENT_BINARY_DIR}/debian-node")
