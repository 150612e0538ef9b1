// milepost-control-ekf: the Control EKF node. /vehicle/command and /localization/eskf in,
// /localization/output out (one per ESKF sample, after its update), counters on /diagnostics.
#include <filesystem>

#include "milepost/common/node_main.hpp"
#include "milepost/common/topics.hpp"
#include "milepost/control_ekf/control_ekf.hpp"
#include "milepost/control_ekf/messages.hpp"
#include "milepost/control_ekf/node_config.hpp"


int main(int argc, char** argv) {
  using namespace milepost;
  NodeMainSpec spec{"milepost-control-ekf", "control_ekf",
                    "Control EKF: fuses the VCU commands with the ESKF's position, speed and heading "
                    "into a smooth, low-lag estimate for downstream control.",
                    {}};
  return run_node<control_ekf::ControlEkfNodeConfig>(
      argc, argv, spec, [](Node& node, const control_ekf::ControlEkfNodeConfig& cfg, const cli::ArgParser& args) {
        const std::string config_path = args.get_optional("config").value_or("");
        if (cfg.model_file.empty()) {
          throw config::ConfigError(config_path.empty() ? "<config>" : config_path, 0, "model_file",
                                    "must name a truck model file (see milepost-sindy)");
        }
        const std::string model_path = control_ekf::resolve_model_path(cfg.model_file, config_path);
        control_ekf::ControlEkf ekf(control_ekf::load_truck_model(model_path), cfg.filter);
        LOG_INFO << "model " << model_path << ": w1 " << ekf.model().w1() << ", w2 " << ekf.model().w2() << ", w3 "
                 << ekf.model().w3() << ", w4 " << ekf.model().w4();

        const TopicSpec& out_spec = *find_topic(topics::kOutput);
        auto out = node.advertise<msg::LocalizationOutput>(out_spec.name, out_spec.qos);
        Counter& commands = node.counter("commands");
        Counter& commands_rejected = node.counter("commands rejected");
        Counter& eskf_in = node.counter("eskf samples");
        Counter& eskf_rejected = node.counter("eskf samples rejected");
        Counter& resets = node.counter("resets");
        Counter& published = node.counter("outputs published");
        Counter& publish_failed = node.counter("outputs failed");
        auto sync = [&] {
          const auto& c = ekf.counters();
          commands = static_cast<int64_t>(c.commands);
          commands_rejected = static_cast<int64_t>(c.commands_rejected);
          eskf_in = static_cast<int64_t>(c.measurements);
          eskf_rejected = static_cast<int64_t>(c.measurements_rejected);
          resets = static_cast<int64_t>(c.resets);
        };
        const TopicSpec& cmd_spec = *find_topic(topics::kVehicleCommand);
        node.subscribe<msg::VehicleCommand>(cmd_spec.name, cmd_spec.qos, [&](const msg::VehicleCommand& c) {
          on_message(ekf, c);
          sync();
        });
        const TopicSpec& eskf_spec = *find_topic(topics::kEskf);
        msg::LocalizationOutput sample;
        node.subscribe<msg::Pva>(eskf_spec.name, eskf_spec.qos, [&](const msg::Pva& p) {
          const bool accepted = on_message(ekf, p);
          sync();
          if (!accepted || !output_message(ekf, &sample)) return;
          (out->publish(sample) ? published : publish_failed)++;
          if (sample.status() == msg::STATUS_OK) {
            node.set_health(msg::DIAG_OK, "running");
          } else {
            node.set_health(msg::DIAG_WARN, sample.status() == msg::STATUS_LOST ? "ESKF lost" : "degraded (no recent command or ESKF degraded)");
          }
        });
        node.every(cfg.report_period_s, [&] {
          const auto& c = ekf.counters();
          LOG_INFO << "commands " << c.commands << " (rejected " << c.commands_rejected << "), eskf " << c.measurements
                   << " (rejected " << c.measurements_rejected << "), resets " << c.resets << ", published "
                   << published.load();
        });
        node.spin();
        return 0;
      });
}
