# milepost_control_ekf: truck model, Control EKF and SINDy identification, a pure library;
# milepost_control_ekf_io: drives from recordings; milepost_control_ekf_experiment: the paper's
# yaw-rate experiment on the simulator. Executables: milepost-control-ekf (the node),
# milepost-sindy (identification), milepost-yaw-rate-experiment.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(milepost_control_ekf STATIC
  src/truck_model.cpp
  src/control_ekf.cpp
  src/messages.cpp
  src/sindy.cpp)
target_include_directories(milepost_control_ekf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_control_ekf PUBLIC milepost_core milepost_msgs Eigen3::Eigen)
milepost_warnings(milepost_control_ekf)

add_library(milepost_control_ekf_io STATIC src/drive_io.cpp)
target_link_libraries(milepost_control_ekf_io PUBLIC milepost_control_ekf milepost_record)
milepost_warnings(milepost_control_ekf_io)

add_library(milepost_control_ekf_experiment STATIC src/yaw_rate_experiment.cpp)
target_link_libraries(milepost_control_ekf_experiment PUBLIC milepost_control_ekf milepost_sim ${OpenCV_LIBS})
milepost_warnings(milepost_control_ekf_experiment)

add_executable(milepost-control-ekf node/control_ekf_main.cpp)
target_link_libraries(milepost-control-ekf PRIVATE milepost_control_ekf milepost_node)
milepost_warnings(milepost-control-ekf)

add_executable(milepost-sindy tools/sindy_main.cpp)
target_link_libraries(milepost-sindy PRIVATE milepost_control_ekf_io)
milepost_warnings(milepost-sindy)

add_executable(milepost-yaw-rate-experiment tools/yaw_rate_experiment_main.cpp)
target_link_libraries(milepost-yaw-rate-experiment PRIVATE milepost_control_ekf_experiment milepost_sim_clip)
milepost_warnings(milepost-yaw-rate-experiment)

set(MILEPOST_CONTROL_EKF_MODELS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/models CACHE INTERNAL "")
