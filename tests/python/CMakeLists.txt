# The Python client (client/python) against the real springtuned, springtune-sim-arm and the
# springtune CLI, with Debian's python3 and its pytest, numpy, matplotlib and tqdm
# (scripts/setup.sh test installs them). /usr/bin/python3 first: a pyenv python3 on PATH has
# none of them.
find_program(SPRINGTUNE_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SPRINGTUNE_PYTHON3)
  find_program(SPRINGTUNE_PYTHON3 NAMES python3 REQUIRED)
endif()
add_test(NAME python_client_test
  COMMAND ${SPRINGTUNE_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_client_test PROPERTIES TIMEOUT 400 ENVIRONMENT
  "SPRINGTUNED=$<TARGET_FILE:springtuned>;SPRINGTUNE_SIM_ARM=$<TARGET_FILE:springtune-sim-arm>;SPRINGTUNE_CLI=$<TARGET_FILE:springtune>;SPRINGTUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
