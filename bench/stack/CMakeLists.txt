# fusion_frame_speed: sensor-fusion's per-frame work in-process (no DDS), against its parts.
# stack_vs_ddsperf.sh: the running stack against the DDS floor (a script, nothing to build).
if(TARGET sensor_fusion_core AND TARGET bunch_generator_core)
  add_executable(fusion_frame_speed fusion_frame_speed.cpp)
  target_link_libraries(fusion_frame_speed PRIVATE sensor_fusion_core bunch_generator_core datethin::bunch
    datethin::warnings)
endif()
