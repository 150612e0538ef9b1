#include "milepost/control_ekf/drive_io.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <milepost/msg/serialization.hpp>
#include <milepost/msg/types.hpp>

#include "milepost/mcap/indexed_reader.hpp"
#include "milepost/record/replay.hpp"

namespace milepost::control_ekf {
namespace {

// Seconds from a whole second near the start, so a double keeps nanoseconds.
double seconds(const msg::Header& h, int64_t* base_sec) {
  if (*base_sec < 0) *base_sec = h.stamp().sec();
  return static_cast<double>(h.stamp().sec() - *base_sec) + 1e-9 * static_cast<double>(h.stamp().nanosec());
}

struct Command {
  double t, steer, a_cmd;
};

}  // namespace

std::vector<DriveSample> read_drive(const std::string& path, const DriveReadOptions& options) {
  std::vector<Command> commands;
  std::vector<DriveSample> states;
  bool saw_state = false, saw_command = false;
  int64_t base_sec = -1;
  try {
    mcap::IndexedReader reader(path);
    mcap::ReadMessagesOptions ro;
    ro.topics = {options.state_topic, options.command_topic};
    reader.read_messages(ro, [&](const mcap::MessageView& view) {
      const std::string& topic = view.channel.topic;
      const std::string type = record::dds_type_of(view.channel, view.schema);
      const std::string what = path + ": a message on " + topic;
      if (topic == options.command_topic) {
        if (type != "milepost::msg::VehicleCommand") {
          throw std::runtime_error(path + ": " + topic + " has type '" + type + "', expected milepost::msg::VehicleCommand");
        }
        msg::VehicleCommand c;
        msg::deserialize(view.message.data, c, what);
        saw_command = true;
        commands.push_back({seconds(c.header(), &base_sec), c.steering_command(), c.acceleration_command()});
      } else if (type == "milepost::msg::GroundTruth") {
        msg::GroundTruth g;
        msg::deserialize(view.message.data, g, what);
        saw_state = true;
        DriveSample s;
        s.t = seconds(g.header(), &base_sec);
        s.v = std::hypot(g.twist().linear().x(), g.twist().linear().y());
        s.r = g.twist().angular().z();
        states.push_back(s);
      } else if (type == "milepost::msg::Pva") {
        msg::Pva p;
        msg::deserialize(view.message.data, p, what);
        saw_state = true;
        DriveSample s;
        s.t = seconds(p.header(), &base_sec);
        s.v = std::hypot(p.velocity().x(), p.velocity().y());
        s.r = p.angular_velocity().z();
        states.push_back(s);
      } else {
        throw std::runtime_error(path + ": " + topic + " has type '" + type +
                                 "', expected milepost::msg::GroundTruth or milepost::msg::Pva");
      }
      return true;
    });
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    throw std::runtime_error(m.rfind(path, 0) == 0 ? m : path + ": " + m);
  }
  if (!saw_state) throw std::runtime_error(path + ": no messages on the state topic " + options.state_topic);
  if (!saw_command) throw std::runtime_error(path + ": no messages on the command topic " + options.command_topic);
  auto by_t = [](const auto& a, const auto& b) { return a.t < b.t; };
  std::stable_sort(commands.begin(), commands.end(), by_t);
  std::stable_sort(states.begin(), states.end(), by_t);
  std::vector<DriveSample> out;
  if (states.empty()) return out;
  // Seconds from the first state.
  const double t0 = states.front().t;
  size_t c = 0;
  for (DriveSample s : states) {
    while (c + 1 < commands.size() && commands[c + 1].t <= s.t) ++c;
    if (commands[c].t > s.t) continue;
    if (!out.empty() && s.t - t0 <= out.back().t) continue;  // duplicate stamp
    s.t -= t0;
    s.steer = commands[c].steer;
    s.a_cmd = commands[c].a_cmd;
    out.push_back(s);
  }
  return out;
}

}  // namespace milepost::control_ekf
