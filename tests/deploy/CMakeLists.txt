# The deployment tests (issue 7, deploy/): the container image built and run for real with
# podman, the systemd unit, the compose files. deploy_test.sh says what each step checks. They
# need root, podman, runc and debootstrap (scripts/setup.sh installs them) and FAIL, saying so,
# without them: they never skip.
#
# deploy_image builds from source inside the image (both cores, RUN_SERIAL so that the
# timed tests around it keep theirs); its base image, apt layers and compiler cache are reused
# from podman's storage on the next run.
set(deploy_env
  SOURCE_DIR=${PROJECT_SOURCE_DIR}
  WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
  SPRINGTUNE_CLI=$<TARGET_FILE:springtune>
  SPRINGTUNED=$<TARGET_FILE:springtuned>)
set(deploy_test ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.sh)

add_test(NAME deploy_tools COMMAND bash ${deploy_test} tools)
set_tests_properties(deploy_tools PROPERTIES ENVIRONMENT "${deploy_env}" TIMEOUT 120
  FIXTURES_SETUP deploy_tools)

add_test(NAME deploy_image COMMAND bash ${deploy_test} image)
set_tests_properties(deploy_image PROPERTIES ENVIRONMENT "${deploy_env}" TIMEOUT 2400
  RUN_SERIAL TRUE FIXTURES_REQUIRED deploy_tools FIXTURES_SETUP deploy_image)

add_test(NAME deploy_containers COMMAND bash ${deploy_test} containers)
set_tests_properties(deploy_containers PROPERTIES ENVIRONMENT "${deploy_env}" TIMEOUT 600
  FIXTURES_REQUIRED deploy_image)

add_test(NAME deploy_systemd_unit COMMAND bash ${deploy_test} unit)
set_tests_properties(deploy_systemd_unit PROPERTIES ENVIRONMENT "${deploy_env}" TIMEOUT 120)

add_test(NAME deploy_compose_files COMMAND bash ${deploy_test} compose)
set_tests_properties(deploy_compose_files PROPERTIES ENVIRONMENT "${deploy_env}" TIMEOUT 120)
