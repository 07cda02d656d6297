# recording_ingest: how fast each recording format takes sample bytes, beside the disk's own
# sequential rate (dd conv=fdatasync) measured in the same run. Prints figures; asserts nothing.
add_executable(recording_ingest ingest.cpp)
target_link_libraries(recording_ingest PRIVATE datethin::recording datethin::runtime CLI11::CLI11 datethin::warnings)
