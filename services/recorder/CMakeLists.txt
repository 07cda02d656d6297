# recorder: record topics into an SQLite recording, report on it, replay it, export it.
add_executable(recorder main.cpp record.cpp replay.cpp)
target_link_libraries(recorder PRIVATE datethin::dds datethin::recording opencv_core opencv_imgcodecs opencv_imgproc
  datethin::warnings)
