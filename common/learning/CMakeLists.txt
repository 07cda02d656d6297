# datethin::learning — MLP, kernel regression, PCA/LLE, metrics, model files. Pure C++ on Eigen.
option(DATETHIN_LEARNING_AVX2 "Build the learning library with AVX2/FMA/F16C (allowed by issue 5; not the bunch library)" ON)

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
)
add_library(datethin::learning ALIAS datethin_learning)
target_include_directories(datethin_learning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(datethin_learning
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads datethin::warnings)
if(DATETHIN_LEARNING_AVX2)
  # PUBLIC on purpose: Eigen is header-only and its configuration must be the same in every
  # translation unit of a program. Built with AVX, Eigen aligns its heap blocks to 32 bytes with its
  # own allocator; a consumer built without AVX uses plain malloc/free, so a matrix crossing the
  # boundary is freed by the wrong allocator (seen here: "double free or corruption"), and pinning the
  # alignment to 16 instead crashes the AVX packing kernels. So everything that links
  # datethin::learning is compiled with the same flags. A program that also links an Eigen-using
  # library built without them (e.g. the bunch library, kept at the baseline ISA for determinism) must
  # not pass Eigen objects between the two, or must configure with -DDATETHIN_LEARNING_AVX2=OFF.
  target_compile_options(datethin_learning PUBLIC -mavx2 -mfma -mf16c)
endif()
set_target_properties(datethin_learning PROPERTIES POSITION_INDEPENDENT_CODE ON)
