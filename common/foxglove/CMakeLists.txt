# Foxglove's well-known message types (https://docs.foxglove.dev/docs/sdk/schemas) as JSON: camera
# frames as foxglove.CompressedImage / foxglove.RawImage and the perception result drawn on them as
# foxglove.ImageAnnotations, with the JSON schemas a file or a live bridge announces them by. Pure
# C++ (no DDS): the MCAP export and the live bridge hand it plain values.
add_library(datethin_foxglove STATIC src/images.cpp)
target_include_directories(datethin_foxglove PUBLIC include)
target_link_libraries(datethin_foxglove PUBLIC nlohmann_json::nlohmann_json PRIVATE datethin::runtime
  datethin::warnings)
add_library(datethin::foxglove ALIAS datethin_foxglove)
