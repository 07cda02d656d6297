# Recordings: an SQLite file (rollback journal, 64 KiB pages) holding serialized samples with their time stamps and
# writer identity, or an MCAP file (mcap_recording.hpp). Pure C++ (no DDS): the recorder service
# feeds it bytes.
add_library(datethin_recording STATIC src/recording.cpp src/mcap_recording.cpp)
target_include_directories(datethin_recording PUBLIC include)
target_link_libraries(datethin_recording PUBLIC SQLite::SQLite3 datethin::mcap PRIVATE datethin::warnings)
add_library(datethin::recording ALIAS datethin_recording)
