# bunch-generator: the bunch model on DDS, and the offline dataset command. The batch policy
# without DDS entities (generator_logic), the node's pure parts (config, sway, sample conversion,
# the ended ledger, the dataset writer) and the node are a library so unit tests reach them
# without a process. The dataset command measures its frames with datethin::vision (the bunch
# library itself knows nothing of perception).
add_library(bunch_generator_core STATIC generator_config.cpp sway.cpp samples.cpp generator_logic.cpp
  generator_node.cpp ended_ledger.cpp dataset_command.cpp)
target_include_directories(bunch_generator_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bunch_generator_core
  PUBLIC datethin::dds datethin::bunch CLI11::CLI11 opencv_core
  PRIVATE datethin::vision opencv_imgcodecs datethin::warnings)

add_executable(bunch-generator main.cpp)
target_link_libraries(bunch-generator PRIVATE bunch_generator_core datethin::warnings)
