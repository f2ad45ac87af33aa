# Script mode: install springtune into WORK_DIR/prefix, configure, build and run the consumers
# of springtune::core, springtune::client and springtune::driver_sdk.
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
foreach(file bin/springtune bin/springtuned bin/springtune-worker
             share/springtune/dashboard/index.html share/springtune/dashboard/assets/app.js
             share/springtune/dashboard/assets/vendor/uPlot.esm.js
             share/springtune/dashboard/assets/examples/index.json)
  if(NOT EXISTS ${WORK_DIR}/prefix/${file})
    message(FATAL_ERROR "install did not put ${file} in the prefix")
  endif()
endforeach()

# The installed daemon finds its dashboard by itself (../share/springtune/dashboard) and serves
# the same page as the build tree's.
run(sh ${CMAKE_CURRENT_LIST_DIR}/fetch_dashboard.sh ${WORK_DIR}/prefix ${WORK_DIR}/serve
    ${WORK_DIR}/index.html)
file(READ ${WORK_DIR}/index.html served)
file(READ ${BUILD_DIR}/server/dashboard/index.html built)
if(NOT served STREQUAL built OR served STREQUAL "")
  file(READ ${WORK_DIR}/serve/springtuned.log log)
  message(FATAL_ERROR "the installed springtuned did not serve the dashboard's page:\n${log}")
endif()
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
# Runs one consumer program and checks the line it printed.
function(expect_output program pattern)
  run(${WORK_DIR}/build/${program})
  message(STATUS "${program} said: ${last_output}")
  if(NOT last_output MATCHES "${pattern}")
    message(FATAL_ERROR "${program} printed an unexpected line: ${last_output}")
  endif()
endfunction()
expect_output(consumer "K = 0\\.200000")
expect_output(client_consumer
  "client for http://\\[::1\\]:8081; https refused: bad_url; event state queued")
expect_output(driver_consumer
  "driver install-consumer: bad name refused: yes; two joints: joint_count; run after stop: ok")
