# libFuzzer targets, one per kind of untrusted input (docs/fuzzing.md). Configured only by the fuzz
# preset (DATETHIN_BUILD_FUZZ, clang): the libraries are built with -fsanitize=fuzzer-no-link,
# address,undefined (cmake/DatethinOptions.cmake) and these targets link libFuzzer's main.
# Each target is a CTest test labelled `fuzz`: a short run (DATETHIN_FUZZ_SECONDS) from a copy of its
# committed seed corpus, failing on any crash, sanitizer report, leak or timeout.
set(DATETHIN_FUZZ_SECONDS 20 CACHE STRING "seconds per fuzz target in the CTest `fuzz` label")

add_custom_target(fuzzers)

function(datethin_add_fuzzer name)
  cmake_parse_arguments(ARG "" "DICT" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS} datethin::warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
  set(_dict "")
  if(ARG_DICT)
    set(_dict ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
  endif()
  add_test(NAME fuzz.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}>
      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${DATETHIN_FUZZ_SECONDS} ${_dict})
  math(EXPR _timeout "${DATETHIN_FUZZ_SECONDS} * 3 + 60")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${_timeout}
    ENVIRONMENT "FUZZ_ARTIFACT_DIR=${CMAKE_BINARY_DIR}/fuzz-artifacts")
endfunction()

datethin_add_fuzzer(frame_perception LIBS datethin::vision opencv_imgcodecs)
datethin_add_fuzzer(json_config DICT json.dict LIBS datethin::runtime)
datethin_add_fuzzer(model_file DICT model.dict LIBS datethin::learning)
datethin_add_fuzzer(json_sample DICT json.dict LIBS datethin::dds)
datethin_add_fuzzer(recording_file LIBS datethin::recording datethin::dds)
datethin_add_fuzzer(typical_trajectory LIBS datethin::motion)
