# datethin-bridge: the Foxglove WebSocket protocol over every contract topic. websocketpp with
# standalone asio (Debian's libwebsocketpp-dev, libasio-dev: header-only, kept by Debian; the
# protocol itself is written here from its public spec).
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

add_executable(datethin-bridge main.cpp bridge_node.cpp)
target_link_libraries(datethin-bridge PRIVATE bridge_core datethin::dds datethin::idl
  datethin::runtime CLI11::CLI11 datethin::warnings)
