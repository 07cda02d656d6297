# meta-mapper: the learned task -> meta parameter mapping as a DDS service, and its offline
# commands (train, evaluate, predict, analyze). The pure logic (mapping.cpp) and the commands are a
# library so unit tests reach them without DDS.
add_library(datethin_meta_mapper STATIC mapping.cpp commands.cpp)
target_include_directories(datethin_meta_mapper PUBLIC .)
target_link_libraries(datethin_meta_mapper PUBLIC datethin::learning datethin::vision_quality CLI11::CLI11 PRIVATE datethin::runtime datethin::warnings)

add_executable(meta-mapper main.cpp mapper_node.cpp)
target_link_libraries(meta-mapper PRIVATE datethin_meta_mapper datethin::dds datethin::warnings)
