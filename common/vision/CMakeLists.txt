# datethin::vision — perception for the thinning task: decode a camera frame, segment the
# spikelets, the minimum-area rectangle (LS, WS, AS), the bundling point in the image and in 3-D.
# Pure C++ on OpenCV and Eigen, no DDS; the sensor-fusion service wraps it.
add_library(datethin_vision
  src/frame.cpp
  src/segmentation.cpp
  src/colour_classes.cpp
  src/rectangle.cpp
  src/perception.cpp
  src/calibration_table.cpp
  src/draw.cpp)
add_library(datethin::vision ALIAS datethin_vision)
# The quality bits alone (datethin/vision/quality.hpp), for the services that read them.
add_library(datethin_vision_quality INTERFACE)
add_library(datethin::vision_quality ALIAS datethin_vision_quality)
target_include_directories(datethin_vision_quality INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(datethin_vision PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(datethin_vision
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc datethin::vision_quality
  PRIVATE opencv_imgcodecs opencv_calib3d datethin::warnings)
set_target_properties(datethin_vision PROPERTIES POSITION_INDEPENDENT_CODE ON)
