# datethin::learning — MLP, kernel regression, PCA/LLE, metrics, model files. Pure C++ on Eigen.
option(DATETHIN_LEARNING_AVX2 "Build the learning library with AVX2/FMA (allowed by issue 5; not the bunch library)" ON)

add_library(datethin_learning
  src/random.cpp
  src/dataset.cpp
  src/normalization.cpp
  src/mlp.cpp
  src/grid_search.cpp
  src/kernel_regression.cpp
  src/metrics.cpp
  src/model_file.cpp
  #src/pca.cpp
  #src/lle.cpp
  #src/plot.cpp
)
add_library(datethin::learning ALIAS datethin_learning)
target_include_directories(datethin_learning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(datethin_learning
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads datethin::warnings)
target_include_directories(datethin_learning SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(DATETHIN_LEARNING_AVX2)
  # Eigen is header-only: the kernels are compiled here, so these flags decide its SIMD width.
  target_compile_options(datethin_learning PRIVATE -mavx2 -mfma)
endif()
# AVX would raise Eigen's heap alignment to 32 bytes in this library only; a matrix allocated here
# and freed in a consumer built without AVX (or the other way round) would then go through mismatched
# allocators. Pinning the alignment to the SSE2 default keeps every translation unit in agreement.
target_compile_definitions(datethin_learning PUBLIC EIGEN_MAX_ALIGN_BYTES=16)
set_target_properties(datethin_learning PROPERTIES POSITION_INDEPENDENT_CODE ON)
