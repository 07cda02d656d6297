# The whole chain as containers (label containers; scripts/test-containers.sh, docs/deployment.md):
# base image, runtime image from bin/, compose through podman's Docker API. Minutes long, root
# only; exit 77 (skipped) without root or the container tools.
add_test(NAME containers_compose_chain
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_compose_chain.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin 12)
set_tests_properties(containers_compose_chain PROPERTIES LABELS containers TIMEOUT 2400 SKIP_RETURN_CODE 77)
