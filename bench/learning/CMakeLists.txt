# Learning benchmarks: epoch time, inference time, kernel regression prediction time.
if(TARGET benchmark::benchmark)
  add_executable(bench_learning bench_learning.cpp)
  target_link_libraries(bench_learning PRIVATE datethin::learning benchmark::benchmark datethin::warnings)
endif()
