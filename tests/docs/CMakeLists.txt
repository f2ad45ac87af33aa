# The documents stand on their own (check_links.py, issue 19): every relative Markdown link of a
# tracked page resolves inside the repository, no tracked file names a path outside it, and every
# option of `springtune-sim-arm --help` is on drivers/SIM_ARM.md.
find_program(SPRINGTUNE_DOCS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SPRINGTUNE_DOCS_PYTHON3)
  find_program(SPRINGTUNE_DOCS_PYTHON3 NAMES python3 REQUIRED)
endif()
add_test(NAME docs_links
  COMMAND ${SPRINGTUNE_DOCS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_links.py
          --repo ${PROJECT_SOURCE_DIR} --sim-arm $<TARGET_FILE:springtune-sim-arm>)
set_tests_properties(docs_links PROPERTIES TIMEOUT 60)
