# vision_bench: accuracy of perception against the exact silhouette rectangle for all nine
# combinations (clean and cluttered), and time per frame at 640x480 and 1280x960.
# vision_figures: docs/img/vision-*.png.
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE datethin::vision datethin::bunch opencv_imgcodecs datethin::warnings)
add_executable(vision_figures vision_figures.cpp)
target_link_libraries(vision_figures PRIVATE datethin::vision datethin::bunch opencv_imgcodecs datethin::warnings)
# perception_speed: perceive() per frame on one core (fastest of repeated runs per frame).
add_executable(perception_speed perception_speed.cpp)
target_link_libraries(perception_speed PRIVATE datethin::vision datethin::bunch datethin::runtime datethin::warnings)
