# datethin-bridge: the Foxglove WebSocket protocol over every contract topic, and the live page.
# websocketpp with standalone asio (Debian's libwebsocketpp-dev, libasio-dev: header-only, kept by
# Debian; the protocol itself is written here from its public spec).
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(Threads REQUIRED)
add_library(bridge_core STATIC bridge_protocol.cpp bridge_server.cpp)
# websocketpp 0.8.2 declares constructors as simple-template-ids, which C++20 forbids.
set_target_properties(bridge_core PROPERTIES CXX_STANDARD 17)
target_include_directories(bridge_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(bridge_core SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_link_libraries(bridge_core PUBLIC nlohmann_json::nlohmann_json PRIVATE Threads::Threads
  datethin::warnings)

# The live page (page/), built into the program so a fresh install serves it with no files beside.
set(_page_files index.html:text/html live.js:text/javascript live.css:text/css)
set(_page_entries "")
foreach(_entry ${_page_files})
  string(REPLACE ":" ";" _parts ${_entry})
  list(GET _parts 0 _name)
  list(GET _parts 1 _type)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/page/${_name} _body)
  if(_body MATCHES "\\)page\"")
    message(FATAL_ERROR "services/bridge/page/${_name} contains )page\" and cannot be embedded")
  endif()
  set(_path "/${_name}")
  if(_name STREQUAL "index.html")
    set(_path "/")
  endif()
  string(APPEND _page_entries
    "    {\"${_path}\", \"${_type}; charset=utf-8\", R\"page(${_body})page\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/${_name})
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/page_files.hpp CONTENT
"#pragma once
// Generated from services/bridge/page/; do not edit.
#include <string_view>
namespace datethin::bridge {
struct PageFile {
  std::string_view path, content_type, body;
};
inline constexpr PageFile kPageFiles[] = {
@_page_entries@};
}  // namespace datethin::bridge
" @ONLY)

add_library(bridge_views STATIC live_views.cpp)
target_include_directories(bridge_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bridge_views PUBLIC datethin::foxglove datethin::dds datethin::idl
  PRIVATE opencv_core opencv_imgcodecs datethin::warnings)

add_executable(datethin-bridge main.cpp bridge_node.cpp)
target_include_directories(datethin-bridge PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(datethin-bridge PRIVATE bridge_core bridge_views datethin::dds datethin::idl
  datethin::runtime CLI11::CLI11 datethin::warnings)
