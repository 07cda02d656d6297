# The soft-ball throwing experiment (thesis 5.1.1, 5.2.1, 6.1, Appendix III; issue 7): datasets through
# the offline throw, baselines and movement error. reproduce.sh drives them with meta-mapper.
foreach(_program throw_dataset throw_movement)
  add_executable(${_program} ${_program}.cpp)
  # The learning is run as the datethin-learn program by reproduce.sh, not linked.
  target_link_libraries(${_program} PRIVATE datethin::robot Eigen3::Eigen datethin::warnings)
  target_compile_definitions(${_program} PRIVATE DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data")
endforeach()
