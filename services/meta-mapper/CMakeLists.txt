# meta-mapper: the learned task -> meta parameter mapping as a DDS service. The mapping
# (mapping.cpp, no IDL types) and the service's logic without DDS entities (mapper_logic.cpp) are a
# library so unit tests reach them without the node. The offline commands that make its models are
# datethin-learn's (services/learn); meta-mapper links them only for its old subcommand aliases.
add_library(datethin_meta_mapper STATIC mapping.cpp mapper_logic.cpp)
target_include_directories(datethin_meta_mapper PUBLIC .)
target_link_libraries(datethin_meta_mapper PUBLIC datethin::learning datethin::vision_quality datethin::runtime
  datethin::dds PRIVATE datethin::warnings)

add_executable(meta-mapper main.cpp mapper_node.cpp)
target_link_libraries(meta-mapper PRIVATE datethin_meta_mapper datethin_learn_commands datethin::dds datethin::warnings)
