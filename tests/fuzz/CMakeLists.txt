# libFuzzer targets for the readers of untrusted text (issue 18): the task parser, the arm-driver
# protocol reader, the result reader, the HTTP request path into the router and the driver
# session's messages into the hub, with AddressSanitizer and UndefinedBehaviorSanitizer.
# libFuzzer needs clang (Debian: clang-14, libclang-rt-14-dev; scripts/setup.sh installs them),
# while the project builds with the default compiler: so only the fuzzed proto and server sources
# are compiled here, by clang, instrumented, and linked before the libraries as built (what they
# add is not instrumented). Without clang++ no libFuzzer target is built or registered.
# Each ctest run is short (12 s a target, bench/README.md has the long run); libFuzzer exits
# non-zero on a crash, a leak, a sanitizer report or an input slower than -timeout.
# The solve-level fuzzer (solve_fuzz.py): mutated examples through the real `springtune solve`,
# 20 s a case, no case started after 35 s (so at most 55 s), from a fixed seed. It needs no clang.
add_test(NAME fuzz_solve_short
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/solve_fuzz.py
                 --cli $<TARGET_FILE:springtune> --examples ${PROJECT_SOURCE_DIR}/examples
                 --seed 18 --budget 35 --bound 20
                 --failures ${CMAKE_CURRENT_BINARY_DIR}/fuzz_solve_failures)
set_tests_properties(fuzz_solve_short PROPERTIES TIMEOUT 120 LABELS fuzz)

find_program(SPRINGTUNE_FUZZ_CLANGXX NAMES clang++ clang++-14)
if(NOT SPRINGTUNE_FUZZ_CLANGXX)
  message(STATUS "fuzz targets: no clang++, not built")
  return()
endif()
pkg_check_modules(FUZZ_URDFDOM REQUIRED urdfdom)
pkg_check_modules(FUZZ_TINYXML REQUIRED tinyxml)
find_package(SQLite3 REQUIRED)

# Line tables only: a finding's stack trace keeps its files and lines, at less compile time.
set(_fuzz_flags -std=c++17 -O1 -gline-tables-only -fno-omit-frame-pointer
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
set(_fuzz_includes -I${PROJECT_SOURCE_DIR}/proto/include -I${PROJECT_SOURCE_DIR}/proto/src
    -I${PROJECT_SOURCE_DIR}/core/include)
get_target_property(_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
foreach(_dir ${_eigen_includes} ${FUZZ_URDFDOM_INCLUDE_DIRS} ${FUZZ_TINYXML_INCLUDE_DIRS})
  list(APPEND _fuzz_includes -I${_dir})
endforeach()
# The server's targets (router, hub) link the store as built, SQLite, libpq, zlib and spdlog
# (Debian's is a compiled library over an external fmt: its definitions must match).
list(APPEND _fuzz_includes -I${PROJECT_SOURCE_DIR}/server/include -I${PROJECT_SOURCE_DIR}/server/src
     -DSPRINGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
get_target_property(_spdlog_defs spdlog::spdlog INTERFACE_COMPILE_DEFINITIONS)
foreach(_def ${_spdlog_defs})
  list(APPEND _fuzz_includes -D${_def})
endforeach()
set(_fuzz_system_libs $<TARGET_FILE:spdlog::spdlog> $<TARGET_FILE:fmt::fmt>
    $<TARGET_FILE:SQLite::SQLite3> $<TARGET_FILE:ZLIB::ZLIB> ${LIBPQ_LDFLAGS} -lpthread)

# springtune_add_fuzzer(NAME SOURCES... CORPUS DIR... [LIBS TARGET...])
# LIBS: libraries as built (not instrumented) linked before proto and core.
function(springtune_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;CORPUS;LIBS" ${ARGN})
  set(_libs)
  foreach(_lib ${ARG_LIBS})
    list(APPEND _libs $<TARGET_FILE:${_lib}>)
  endforeach()
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/${name})
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${SPRINGTUNE_FUZZ_CLANGXX} ${_fuzz_flags} ${_fuzz_includes} ${ARG_SOURCES} ${_libs}
            $<TARGET_FILE:springtune_proto> $<TARGET_FILE:springtune_core>
            ${FUZZ_URDFDOM_LDFLAGS} ${FUZZ_TINYXML_LDFLAGS}
            ${IPOPT_LDFLAGS} ${_fuzz_system_libs} -o ${_out}
    DEPENDS ${ARG_SOURCES} springtune_proto springtune_core ${ARG_LIBS}
    COMMENT "fuzz target ${name} (clang, ASan + UBSan)"
    VERBATIM)
  add_custom_target(${name}_build ALL DEPENDS ${_out})
  # New inputs go to a scratch corpus in the build tree; the seeds stay as they are.
  set(_scratch ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  add_test(NAME ${name}_short
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   UBSAN_OPTIONS=print_stacktrace=1
                   ${_out} -max_total_time=12 -timeout=10 -rss_limit_mb=2048
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}- ${_scratch} ${ARG_CORPUS})
  set_tests_properties(${name}_short PROPERTIES TIMEOUT 120 LABELS fuzz
                       FIXTURES_REQUIRED ${name}_scratch)
  add_test(NAME ${name}_scratch_dir COMMAND ${CMAKE_COMMAND} -E make_directory ${_scratch})
  set_tests_properties(${name}_scratch_dir PROPERTIES FIXTURES_SETUP ${name}_scratch)
endfunction()

set(_proto ${PROJECT_SOURCE_DIR}/proto/src)
springtune_add_fuzzer(fuzz_task_parser
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/task_parser_fuzzer.cpp ${_proto}/error.cpp
          ${_proto}/json_reader.cpp ${_proto}/json_text.cpp ${_proto}/task.cpp
          ${_proto}/plausibility.cpp ${_proto}/urdf_robot.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/examples)
springtune_add_fuzzer(fuzz_driver_protocol
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/driver_protocol_fuzzer.cpp ${_proto}/error.cpp
          ${_proto}/json_reader.cpp ${_proto}/json_text.cpp ${_proto}/driver_message_readers.cpp
          ${_proto}/driver_message_writers.cpp ${_proto}/job_dispatch.cpp
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/driver)
springtune_add_fuzzer(fuzz_result_reader
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/result_reader_fuzzer.cpp ${_proto}/error.cpp
          ${_proto}/json_reader.cpp ${_proto}/json_text.cpp ${_proto}/driver_message_readers.cpp
          ${_proto}/driver_message_writers.cpp ${_proto}/job_dispatch.cpp
          ${_proto}/result_reader.cpp ${_proto}/spring_choice.cpp
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/result)
set(_server ${PROJECT_SOURCE_DIR}/server/src)
springtune_add_fuzzer(fuzz_http_request
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/http_request_fuzzer.cpp ${_server}/router.cpp
          ${_server}/error_status.cpp ${_server}/driver_hub.cpp ${_server}/static_assets.cpp ${_server}/encoded_document.cpp
          ${_server}/job_document_cache.cpp
  LIBS springtune_server_store
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/http)
springtune_add_fuzzer(fuzz_driver_session
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/driver_session_fuzzer.cpp ${_server}/driver_hub.cpp
          ${_server}/driver_connection_state.cpp
          ${_proto}/error.cpp ${_proto}/json_reader.cpp ${_proto}/json_text.cpp
          ${_proto}/driver_message_readers.cpp ${_proto}/driver_message_writers.cpp
          ${_proto}/job_dispatch.cpp
  LIBS springtune_server_store
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/session)
