# datethin-learn: the offline learning workbench (train, evaluate, predict, analyze), apart from the
# meta-mapper service that serves its models. The commands are a library: meta-mapper keeps its old
# subcommands as aliases for a while and runs them through it.
add_library(datethin_learn_commands STATIC commands.cpp)
target_include_directories(datethin_learn_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(datethin_learn_commands
  PUBLIC datethin::learning CLI11::CLI11
  PRIVATE datethin_meta_mapper datethin::warnings)

add_executable(datethin-learn main.cpp)
target_link_libraries(datethin-learn PRIVATE datethin_learn_commands datethin::runtime datethin::warnings)
