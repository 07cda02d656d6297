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

# The topic tests start this program: build it with them (tests/integration lists the other
# services itself; deferred because that directory is read after this one).
function(datethin_live_feed_before_topic_tests)
  if(TARGET topic_tests)
    add_dependencies(topic_tests datethin-live-feed)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL datethin_live_feed_before_topic_tests)
