# milepost_eskf: the error-state Kalman filter (pure library); milepost-eskf: its node.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

add_library(milepost_eskf STATIC
  src/config.cpp
  src/error_state.cpp
  src/gnss.cpp
  src/eskf.cpp
  src/start.cpp
  src/status.cpp
  src/messages.cpp)
target_include_directories(milepost_eskf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(milepost_eskf PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(milepost_eskf PUBLIC milepost_core milepost_msgs Eigen3::Eigen ${GeographicLib_LIBRARIES})
milepost_warnings(milepost_eskf)

add_executable(milepost-eskf node/eskf_main.cpp)
target_link_libraries(milepost-eskf PRIVATE milepost_eskf milepost_node)
milepost_warnings(milepost-eskf)
