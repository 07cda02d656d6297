# Foxglove's well-known message types (https://docs.foxglove.dev/docs/sdk/schemas) as JSON: camera
# frames as foxglove.CompressedImage / foxglove.RawImage, the perception result drawn on them as
# foxglove.ImageAnnotations (paired with their frame by the Annotator), the arm's tool paths as a
# foxglove.SceneUpdate, with the JSON schemas a file or a live bridge announces them by. Pure C++
# (no DDS): the MCAP export and the live bridge hand it plain values.
add_library(datethin_foxglove STATIC src/images.cpp src/annotator.cpp src/scene.cpp)
target_include_directories(datethin_foxglove PUBLIC include)
target_link_libraries(datethin_foxglove PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE datethin::runtime datethin::warnings)
add_library(datethin::foxglove ALIAS datethin_foxglove)
