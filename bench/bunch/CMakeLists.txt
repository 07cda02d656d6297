# bunch_samples: regenerates docs/img/bunch-*.png and the p13 table of docs/bunch-model.md.
add_executable(bunch_samples bunch_samples.cpp)
target_link_libraries(bunch_samples PRIVATE datethin::bunch opencv_imgcodecs opencv_imgproc datethin::warnings)

if(TARGET benchmark::benchmark)
  add_executable(bench_bunch bench_bunch.cpp)
  target_link_libraries(bench_bunch PRIVATE datethin::bunch benchmark::benchmark Threads::Threads datethin::warnings)
endif()
