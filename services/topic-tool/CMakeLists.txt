# datethin-topic: poke at a running stack (list, echo, pub, hz), like `ros2 topic`.
add_executable(datethin-topic main.cpp topic_tool.cpp)
target_link_libraries(datethin-topic PRIVATE datethin::dds datethin::warnings)
