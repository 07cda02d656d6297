# fusion_frame_speed: sensor-fusion's per-frame work in-process (no DDS), against its parts.
# frame_floor: a 1280x960 CameraFrame through this project's typed writer and reader, nothing else.
# stack_vs_ddsperf.sh: the running stack against the DDS floor (a script, nothing to build).
if(TARGET sensor_fusion_core AND TARGET bunch_generator_core)
  add_executable(fusion_frame_speed fusion_frame_speed.cpp)
  target_link_libraries(fusion_frame_speed PRIVATE sensor_fusion_core bunch_generator_core datethin::bunch
    datethin::runtime
    datethin::warnings)
endif()
add_executable(frame_floor frame_floor.cpp)
target_link_libraries(frame_floor PRIVATE datethin::dds datethin::runtime CLI11::CLI11 datethin::warnings)
