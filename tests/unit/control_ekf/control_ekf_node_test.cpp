// milepost-control-ekf as a process: fed commands and ESKF samples over DDS it publishes one
// output per ESKF sample, the same as the library fed the same stream, and stops on SIGTERM.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <thread>

#include "milepost/common/node.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/messages.hpp"
#include <milepost/msg/eigen.hpp>
#include "process_util.hpp"
#include "scratch_dir.hpp"

namespace milepost::control_ekf {
namespace {

msg::Header header(int64_t t) {
  msg::Header h;
  h.stamp(to_msg_time(t));
  h.frame_id("utm");
  return h;
}

TEST(ControlEkfNode, OverDdsItMatchesTheLibraryFedTheSameStream) {
  const int domain = milepost::testing::unique_domain(130);
  const std::string model = std::string(MILEPOST_CONTROL_EKF_MODELS_DIR) + "/sim_truck.yaml";
  const test::ScratchDir dir("milepost_control_ekf_node_test");
  const std::string log_file = dir.file("node.log");
  const pid_t child = milepost::testing::spawn(
      {MILEPOST_CONTROL_EKF_BIN, "--domain", std::to_string(domain), "--set", "model_file=" + model}, {}, log_file);
  ASSERT_GT(child, 0);

  NodeOptions options;
  options.domain_id = domain;
  options.heartbeat = false;
  Node node("control_ekf_node_test", options);
  auto pub_cmd = node.advertise<msg::VehicleCommand>(topics::kVehicleCommand, find_topic(topics::kVehicleCommand)->qos);
  auto pub_eskf = node.advertise<msg::Pva>(topics::kEskf, find_topic(topics::kEskf)->qos);
  std::vector<msg::LocalizationOutput> received;
  auto sub = node.subscribe<msg::LocalizationOutput>(
      topics::kOutput, find_topic(topics::kOutput)->qos,
      [&](const msg::LocalizationOutput& o) { received.push_back(o); }, 1000);
  ASSERT_TRUE(pub_cmd->wait_for_subscribers(1, std::chrono::seconds(20)));
  ASSERT_TRUE(pub_eskf->wait_for_subscribers(1, std::chrono::seconds(20)));
  ASSERT_TRUE(node.executor().run_until([&] { return sub->matched() > 0; }, std::chrono::seconds(20)));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  ControlEkf reference(load_truck_model(model));
  std::vector<msg::LocalizationOutput> expected;
  const int64_t t0 = 1700000000LL * 1000000000LL;
  double x = 620000.0, y = 3460000.0, psi = 0.4;
  for (int k = 0; k < 300; ++k) {
    const int64_t t = t0 + k * 10000000LL;
    const double r = 0.02 * std::sin(0.02 * k);
    if (k % 2 == 0) {
      msg::VehicleCommand c;
      c.header(header(t - 5000000LL));  // between ESKF samples: the order of the two topics does not matter
      c.steering_command(0.015 * std::sin(0.02 * k + 0.3));
      c.acceleration_command(0.1);
      on_message(reference, c);
      pub_cmd->publish(c);
    }
    msg::Pva p;
    p.header(header(t));
    p.pose().position().x(x);
    p.pose().position().y(y);
    p.pose().position().z(150.0);
    p.pose().orientation(msg::from_eigen(rpy_to_quaternion(0.0, 0.0, psi)));
    p.velocity().x(30.0 * std::cos(psi));
    p.velocity().y(30.0 * std::sin(psi));
    p.angular_velocity().z(r);
    on_message(reference, p);
    msg::LocalizationOutput o;
    output_message(reference, &o);
    expected.push_back(o);
    pub_eskf->publish(p);
    x += 30.0 * std::cos(psi) * 0.01;
    y += 30.0 * std::sin(psi) * 0.01;
    psi += r * 0.01;
    std::this_thread::sleep_for(std::chrono::microseconds(1500));
    node.executor().run_ready();
  }
  node.executor().run_until([&] { return received.size() >= expected.size(); }, std::chrono::seconds(10));
  kill(child, SIGTERM);
  EXPECT_EQ(milepost::testing::wait_exit(child, std::chrono::seconds(20)), 0) << milepost::testing::read_file(log_file);
  ASSERT_EQ(received.size(), expected.size()) << milepost::testing::read_file(log_file);
  for (size_t i = 0; i < expected.size(); i += 50) {
    EXPECT_EQ(received[i].header().stamp().nanosec(), expected[i].header().stamp().nanosec());
    EXPECT_NEAR(received[i].yaw_rate(), expected[i].yaw_rate(), 1e-9) << i;
    EXPECT_NEAR(received[i].pose().position().x(), expected[i].pose().position().x(), 1e-6) << i;
    EXPECT_DOUBLE_EQ(received[i].pose().position().z(), 150.0);
  }
}

}  // namespace
}  // namespace milepost::control_ekf
