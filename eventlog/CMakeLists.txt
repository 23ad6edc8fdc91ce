# A run's event log: an append-only file of checksummed chute.v1.EventRecord
# records. zlib supplies the CRC-32.
find_package(ZLIB REQUIRED)

add_library(chute_eventlog STATIC chute_eventlog/event_log.cpp)
target_include_directories(chute_eventlog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(chute_eventlog PUBLIC chute_proto PRIVATE ZLIB::ZLIB chute_warnings)
