# The topic contract. idlc generates C types and descriptors from datethin.idl.
# idlc_generate makes an INTERFACE library that carries the generated .c: linking it into two
# libraries of one binary would define every descriptor twice, so it is compiled exactly once
# here, into the static library datethin::idl, which everything else links.
idlc_generate(TARGET datethin_idl_generated FILES datethin.idl WARNINGS no-implicit-extensibility)

add_library(datethin_idl STATIC)
target_link_libraries(datethin_idl PRIVATE datethin_idl_generated)
# Generated code is not ours: no project warning set, and consumers see it as a system header.
target_include_directories(datethin_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(datethin_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(datethin_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(datethin::idl ALIAS datethin_idl)

# The IDL text itself, for files that carry their schema (MCAP recordings name each type's
# definition in it): datethin/idl_text.hpp, regenerated when datethin.idl changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/datethin.idl _idl_text)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/datethin/idl_text.hpp.in
  "#pragma once\n// Generated from idl/datethin.idl; do not edit.\n#include <string_view>\n"
  "namespace datethin {\ninline constexpr std::string_view kIdlText = R\"idl(@_idl_text@)idl\";\n}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/datethin/idl_text.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/datethin/idl_text.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/datethin.idl)
