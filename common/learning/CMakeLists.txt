# datethin::learning — MLP, kernel regression, PCA/LLE, metrics, model files. Pure C++ on Eigen.
option(DATETHIN_LEARNING_AVX2 "Build the learning kernels with AVX2/FMA/F16C (allowed by issue 5)" ON)

add_library(datethin_learning
  src/random.cpp
  src/dataset.cpp
  src/normalization.cpp
  src/mlp.cpp
  src/half_mlp.cpp
  src/grid_search.cpp
  src/kernel_regression.cpp
  src/metrics.cpp
  src/model_file.cpp
  src/pca.cpp
  src/lle.cpp
  src/plot.cpp
  src/simd_kernels.cpp
)
add_library(datethin::learning ALIAS datethin_learning)
target_include_directories(datethin_learning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(datethin_learning
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads datethin::warnings)
if(DATETHIN_LEARNING_AVX2)
  # Only the kernels (simd_kernels.cpp) are built with AVX2/FMA/F16C. They take raw pointers and no
  # Eigen type, so no Eigen object built with one alignment meets code built with another (with
  # the flags PUBLIC, Eigen's 32-byte heap blocks were freed by a baseline consumer's allocator:
  # "double free or corruption"); the rest of the library and everything that links it stay at
  # the baseline ISA. Kept out of the unity batches, which would give their other files the flags.
  set_source_files_properties(src/simd_kernels.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-mf16c"
    SKIP_UNITY_BUILD_INCLUSION ON)
endif()
set_target_properties(datethin_learning PROPERTIES POSITION_INDEPENDENT_CODE ON)
