# The recording and replay logic (no DDS: milepost_record) and the DDS recorder and replayer
# processes on top of it.
add_library(milepost_record STATIC src/recording.cpp src/replay.cpp)
target_include_directories(milepost_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_record PUBLIC milepost_mcap milepost_idl milepost_core)
milepost_warnings(milepost_record)

add_executable(milepost-record node/record_main.cpp)
target_link_libraries(milepost-record PRIVATE milepost_record milepost_node)
milepost_warnings(milepost-record)

add_executable(milepost-replay node/replay_main.cpp)
target_link_libraries(milepost-replay PRIVATE milepost_record milepost_node)
milepost_warnings(milepost-replay)
