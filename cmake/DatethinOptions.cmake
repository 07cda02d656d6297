# Project-wide compile settings, applied to our own targets through datethin::warnings.
add_library(datethin_warnings INTERFACE)
add_library(datethin::warnings ALIAS datethin_warnings)
target_compile_options(datethin_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
    -Woverloaded-virtual -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough>)
if(DATETHIN_WERROR)
  target_compile_options(datethin_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # A unity source includes the .cpp files, and GCC then takes a test fixture in a file's anonymous
  # namespace (gtest derives a class from it) for a header's type with internal linkage.
  target_compile_options(datethin_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Wno-subobject-linkage>)
endif()

if(DATETHIN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DATETHIN_BUILD_FUZZ)
  # Every library is instrumented for coverage (fuzzer-no-link), ASan and UBSan; only the fuzz
  # targets link libFuzzer itself (-fsanitize=fuzzer, fuzz/CMakeLists.txt).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DATETHIN_BUILD_FUZZ needs clang (libFuzzer); use the fuzz preset")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DATETHIN_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# The threaded unit tests (label `tsan`), built by scripts/test-tsan.sh in the tsan preset.
add_custom_target(datethin_tsan_tests)

# datethin_add_unit_test(NAME SOURCES... LIBS ...): a GoogleTest binary labelled `unit`.
function(datethin_add_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock datethin_test_support datethin::warnings)
  set(_labels unit ${ARG_LABELS})
  if("tsan" IN_LIST ARG_LABELS)
    add_dependencies(datethin_tsan_tests ${name})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  if(ARG_LABELS)
    # More than one label cannot go through gtest_discover_tests (its PROPERTIES are written out
    # unquoted: "unit;tsan" became LABELS unit plus a property named tsan), so a CTest include
    # file, read after the discovered list, sets them on every test of the binary.
    set(_script ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    file(WRITE ${_script}
      "if(DEFINED ${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${_labels}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_script})
  endif()
endfunction()

# datethin_add_rooms(DIR): add_subdirectory for every folder of DIR that has a CMakeLists.txt,
# so a new library, service, test or benchmark folder needs no edit elsewhere.
function(datethin_add_rooms dir)
  file(GLOB _rooms LIST_DIRECTORIES true ${dir}/*)
  foreach(_room IN LISTS _rooms)
    if(EXISTS ${_room}/CMakeLists.txt)
      add_subdirectory(${_room})
    endif()
  endforeach()
endfunction()
