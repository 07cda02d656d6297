# datethin-report: the main job's summary and report folder (HTML + PNG) from a recording.
# The logic is the static library (chain statistics without DDS, the recording reader, the pictures),
# unit-tested in tests/unit/report/.
find_package(fmt REQUIRED)
add_library(datethin_report STATIC chain.cpp run_data.cpp report_page.cpp)
target_include_directories(datethin_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(datethin_report
  PUBLIC datethin::dds datethin::recording datethin::vision nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE bunch_generator_core datethin::bunch opencv_imgcodecs opencv_imgproc datethin::warnings)

add_executable(datethin-report main.cpp)
target_link_libraries(datethin-report PRIVATE datethin_report datethin::runtime CLI11::CLI11 datethin::warnings)
