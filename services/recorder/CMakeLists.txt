# recorder: record topics into an SQLite recording, report on it, replay it, export it.
add_executable(recorder main.cpp record.cpp replay.cpp mcap_export.cpp camera_channels.cpp)
target_link_libraries(recorder PRIVATE datethin::dds datethin::recording datethin::mcap datethin::foxglove Eigen3::Eigen opencv_core opencv_imgcodecs opencv_imgproc
  datethin::warnings)
