# Thin RAII C++ layer over the Cyclone DDS C API, the topic table with its QoS, JSON conversion of
# every topic type, and the service runtime's DDS half (ServiceNode). The only room that
# includes dds/dds.h.
file(READ ${CMAKE_SOURCE_DIR}/deploy/cyclonedds-loopback.xml _loopback_xml)
string(REGEX REPLACE "<\\?xml[^>]*\\?>" "" _loopback_xml "${_loopback_xml}")
string(REGEX REPLACE "<!--[^>]*-->" "" _loopback_xml "${_loopback_xml}")
string(STRIP "${_loopback_xml}" _loopback_xml)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/dds_config_default.hpp.in
  "#pragma once\n// Generated from deploy/cyclonedds-loopback.xml; do not edit.\n#include <string_view>\n"
  "inline constexpr std::string_view kLoopbackDdsConfig = R\"xml(@_loopback_xml@)xml\";\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/dds_config_default.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/dds_config_default.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/deploy/cyclonedds-loopback.xml)

add_library(datethin_dds STATIC
  src/entity.cpp
  src/waitset.cpp
  src/json.cpp
  src/node.cpp
  src/service_main.cpp
  src/raw.cpp
  src/in_place.cpp
  src/sequence_gaps.cpp
  src/checks.cpp
  src/contract.cpp)
target_include_directories(datethin_dds PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(datethin_dds
  PUBLIC datethin::idl datethin::runtime datethin::foxglove nlohmann_json::nlohmann_json
  PRIVATE datethin::warnings)
add_library(datethin::dds ALIAS datethin_dds)
