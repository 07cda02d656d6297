# Service runtime, the part without DDS: command line, JSON config with a schema, structured logs,
# the clock that follows simulated time, counters, input validation helpers and
# the one shape of a refusal, base64.
find_package(spdlog REQUIRED)
add_library(datethin_runtime STATIC
  src/config.cpp
  src/log.cpp
  src/clock.cpp
  src/options.cpp
  src/validate.cpp
  src/refusal.cpp
  src/partition.cpp
  src/memory.cpp
  src/task_book.cpp
  src/base64.cpp)
target_include_directories(datethin_runtime PUBLIC include)
target_compile_definitions(datethin_runtime PRIVATE DATETHIN_VERSION="${PROJECT_VERSION}")
target_link_libraries(datethin_runtime
  PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog CLI11::CLI11 Threads::Threads
  PRIVATE datethin::warnings)
add_library(datethin::runtime ALIAS datethin_runtime)
