# sensor-fusion: CameraFrame + SonarReading in, TaskParameters out (perception in datethin::vision).
add_executable(sensor-fusion main.cpp fusion_node.cpp)
target_link_libraries(sensor-fusion PRIVATE datethin::dds datethin::vision datethin::warnings)

# The topic test renders its frames with the bunch library and measures with the vision library.
