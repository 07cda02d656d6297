# datethin::bunch — the stochastic Medjool date bunch model (thesis ch. 3, Table 2), its synthetic
# camera and sonar, ground truth and the offline dataset writer. Pure C++, no DDS.
add_library(datethin_bunch
  src/parameter_table.cpp
  src/distribution.cpp
  src/bunch.cpp
  src/ground_truth.cpp
  src/camera.cpp
  src/render.cpp
  src/sonar.cpp
  src/dataset.cpp)
add_library(datethin::bunch ALIAS datethin_bunch)
target_include_directories(datethin_bunch PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(datethin_bunch
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE opencv_imgcodecs Threads::Threads datethin::warnings)
# Byte-identical bunches per seed: no fused multiply-add contraction, baseline instruction set only
# (no -march flags anywhere in this target).
target_compile_options(datethin_bunch PRIVATE -ffp-contract=off -O3)
