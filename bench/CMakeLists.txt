# Benchmarks and experiment reproductions: built, never run as tests. One folder per room.
datethin_add_rooms(${CMAKE_CURRENT_SOURCE_DIR})
