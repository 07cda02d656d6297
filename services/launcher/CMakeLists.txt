# datethin-launch: the native launcher. Starts the services listed in deploy/docker-compose.yml
# (the same list docker-compose uses), prefixes their log lines, restarts by policy, stops on Ctrl-C.
find_package(yaml-cpp REQUIRED)
add_library(datethin_launcher STATIC compose.cpp supervisor.cpp)
target_include_directories(datethin_launcher PUBLIC .)
target_link_libraries(datethin_launcher PUBLIC yaml-cpp PRIVATE datethin::warnings)
target_compile_definitions(datethin_launcher PRIVATE DATETHIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(datethin-launch main.cpp)
target_link_libraries(datethin-launch PRIVATE datethin_launcher datethin::runtime datethin::warnings)
target_compile_definitions(datethin-launch PRIVATE DATETHIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
