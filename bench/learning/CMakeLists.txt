# Learning benchmarks: epoch time, inference time, kernel regression prediction time.
if(TARGET benchmark::benchmark)
  add_executable(bench_learning bench_learning.cpp)
  target_link_libraries(bench_learning PRIVATE datethin::learning benchmark::benchmark datethin::warnings)
endif()

# Not a timing benchmark: trains the thesis' winning 21x128 architecture and kernel ridge on a smooth
# synthetic 4 -> 1 task (800 train / 200 test) and prints MSAE beside the trivial predictor.
add_executable(learning_synthetic_fit synthetic_fit.cpp)
target_link_libraries(learning_synthetic_fit PRIVATE datethin::learning datethin::warnings)
