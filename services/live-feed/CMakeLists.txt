# datethin-live-feed: image directory / video file / camera device + sonar CSV -> CameraFrame and
# SonarReading. The source, sonar log and settings are a library so unit tests reach them.
find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
add_library(live_feed_core STATIC frame_source.cpp sonar_log.cpp feed_settings.cpp feed_node.cpp)
target_include_directories(live_feed_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(live_feed_core
  PUBLIC datethin::dds datethin::runtime CLI11::CLI11 Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio datethin::warnings)

add_executable(datethin-live-feed main.cpp)
target_link_libraries(datethin-live-feed PRIVATE live_feed_core datethin::warnings)
