# Unit tests mirror the source tree; every suite runs through ctest.
find_package(GTest REQUIRED)
include(GoogleTest)

# The unit tests (label `unit`): in-process suites of core, proto, server and drivers that start
# no daemon, browser, container or program of ours (server_store_test's PostgreSQL cases start a
# cluster: the sanitizer run leaves them out by name). `springtune_unit_tests` builds just them,
# for the sanitizer run (CMakePresets.json, preset `asan`). Suites that link the daemon's or the
# SDK's Beast sessions (server_driver_hub_test, server_router_dashboard_test, drivers_sdk_test)
# are not among them: instrumented, http_server.cpp, the two driver sessions and the SDK's fake
# daemon alone took 343 of that build's ~1,470 CPU-s; fuzz_driver_session (tests/fuzz) runs the daemon side of a driver connection under ASan.
add_custom_target(springtune_unit_tests)

# springtune_add_test(NAME [UNIT] SOURCES... LIBS ...)
function(springtune_add_test name)
  cmake_parse_arguments(ARG "UNIT" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SPRINGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SPRINGTUNE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(properties TIMEOUT 600)
  if(ARG_UNIT)
    list(APPEND properties LABELS unit)
    add_dependencies(springtune_unit_tests ${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(client)
add_subdirectory(server)
add_subdirectory(drivers)
add_subdirectory(install)
# The documents stand on their own: links resolve inside the repository (issue 19).
add_subdirectory(docs)
# libFuzzer targets of the untrusted-text readers, when clang is there (issue 18).
add_subdirectory(fuzz)
# The Python client (client/python), with pytest against the real daemon and sim arm.
add_subdirectory(python)
# The dashboard's browser tests, when the build assembles it (SPRINGTUNE_DASHBOARD).
if(SPRINGTUNE_DASHBOARD)
  add_subdirectory(dashboard)
endif()
# The container image, compose files and systemd unit (deploy/), built and run with podman.
add_subdirectory(deploy)

# The benchmark's Python baselines check themselves (dynamics against the numeric Newton–Euler,
# the exact gradient against central differences): a wrong baseline makes every ratio wrong.
if(SPRINGTUNE_BUILD_BENCH)
  foreach(_baseline scipy_optimize sympy_optimize)
    add_test(NAME bench_baseline_${_baseline}_selftest
             COMMAND ${SPRINGTUNE_BENCH_PYTHON}
                     ${PROJECT_SOURCE_DIR}/bench/baselines/${_baseline}.py --selftest)
    set_tests_properties(bench_baseline_${_baseline}_selftest PROPERTIES TIMEOUT 300)
  endforeach()
endif()
