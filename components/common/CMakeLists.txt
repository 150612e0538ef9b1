# milepost_common: the node kit (participant, typed pub/sub, executor, QoS, config, logging,
# shutdown, diagnostics) and the IDL reflection used to describe and decode our types.
add_library(milepost_common STATIC
  src/log.cpp
  src/config.cpp
  src/cli.cpp
  src/domain.cpp
  src/qos.cpp
  src/executor.cpp
  src/shutdown.cpp
  src/participant.cpp
  src/node.cpp
  src/raw_topic.cpp
  src/topics.cpp
  src/discovery.cpp
  src/idl_reflection.cpp
  src/cdr_value.cpp
  src/chi_square.cpp)
target_include_directories(milepost_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_common PUBLIC milepost_msgs fastrtps fastcdr yaml-cpp Threads::Threads)
target_compile_definitions(milepost_common PRIVATE
  MILEPOST_DDS_PROFILE_DEFAULT="${MILEPOST_DDS_PROFILE_DEFAULT}")
milepost_warnings(milepost_common)

add_executable(milepost-topic tools/topic_main.cpp)
target_link_libraries(milepost-topic PRIVATE milepost_common)
milepost_warnings(milepost-topic)

add_executable(milepost-demo-node tools/demo_node_main.cpp)
target_link_libraries(milepost-demo-node PRIVATE milepost_common)
milepost_warnings(milepost-demo-node)
