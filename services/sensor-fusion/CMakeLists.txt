# sensor-fusion: CameraFrame + SonarReading in, TaskParameters out (perception in datethin::vision).
# The pairing and task logic (fusion_logic.cpp) is a library so unit tests reach it without DDS.
add_library(sensor_fusion_core STATIC fusion_logic.cpp fusion_node.cpp)
target_include_directories(sensor_fusion_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sensor_fusion_core PUBLIC datethin::dds datethin::vision PRIVATE datethin::warnings)

add_executable(sensor-fusion main.cpp)
target_link_libraries(sensor-fusion PRIVATE sensor_fusion_core datethin::warnings)
