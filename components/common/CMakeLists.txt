# Three libraries, from the bottom up (README "Layout"):
# milepost_core: what every library may use, with no DDS: logging, configuration, command lines,
#   chi-square, the topic contract and its QoS presets, the status names, time, angles, pose
#   tracks, text and JSON (headers).
add_library(milepost_core STATIC
  src/log.cpp
  src/config.cpp
  src/cli.cpp
  src/memory.cpp
  src/qos.cpp
  src/topics.cpp
  src/chi_square.cpp
  src/text.cpp
  src/frame_error.cpp)
target_include_directories(milepost_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_core PUBLIC milepost_msgs Eigen3::Eigen yaml-cpp Threads::Threads)
milepost_warnings(milepost_core)

# milepost_idl: the IDL reflection (parse our IDL text, describe a type) and CDR decoding of
#   any described type, for the recorder's schemas and field-by-field echo. No DDS.
add_library(milepost_idl STATIC
  src/idl_lexer.cpp
  src/idl_parser.cpp
  src/idl_const_expr.cpp
  src/idl_reflection.cpp
  src/idl_schema.cpp
  src/cdr_value.cpp
  src/cdr_text.cpp)
target_link_libraries(milepost_idl PUBLIC milepost_core)
milepost_warnings(milepost_idl)

# milepost_node: the node kit, the only library here that links Fast DDS: participant, DDS QoS,
#   typed and raw pub/sub, executor, shutdown, discovery, diagnostics, node main.
add_library(milepost_node STATIC
  src/domain.cpp
  src/dds_qos.cpp
  src/executor.cpp
  src/shutdown.cpp
  src/participant.cpp
  src/node.cpp
  src/raw_topic.cpp
  src/discovery.cpp)
target_link_libraries(milepost_node PUBLIC milepost_core milepost_msgs_dds fastrtps fastcdr)
target_compile_definitions(milepost_node PRIVATE
  MILEPOST_DDS_PROFILE_DEFAULT="${MILEPOST_DDS_PROFILE_DEFAULT}")
milepost_warnings(milepost_node)

add_executable(milepost-topic node/topic_main.cpp)
target_link_libraries(milepost-topic PRIVATE milepost_node milepost_idl)
milepost_warnings(milepost-topic)

add_executable(milepost-demo-node node/demo_node_main.cpp)
target_link_libraries(milepost-demo-node PRIVATE milepost_node)
milepost_warnings(milepost-demo-node)
