// `umbra devices`: the devices found on this machine (the simulated ones always) and every backend with its
// capabilities, listed from the registry's data (drivers/device_listing.h).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cstdio>

#include "drivers/device_listing.h"
#include "tools/command.h"

namespace umbra::tools {
namespace {

class DevicesCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.add_flag("--capabilities", show_capabilities_, "also list every backend's settings");
    sub.add_flag("--all-usb", all_usb_,
                 "also list every USB device by VID:PID (UTT/1 FPGA tagger candidates)");
  }

  Status Run(const CommonFlags& flags) override {
    const drivers::MachineScan scan = drivers::ScanMachine();
    const nlohmann::json j = drivers::DevicesToJson(scan, all_usb_);
    if (flags.json || flags.quiet) {
      PrintSummary(j, flags);
      return Status::Ok();
    }
    std::printf("devices:\n");
    for (const auto& d : j["devices"])
      std::printf("  %-6s %-40s %s\n", d["kind"].get<std::string>().c_str(),
                  d["connection"].get<std::string>().c_str(), d["description"].get<std::string>().c_str());
    std::printf("PicoQuant libraries:\n");
    for (const auto& [name, path] : j["picoquant_libraries"].items())
      std::printf("  %s: %s\n", name.c_str(), path.is_null() ? "not found" : path.get<std::string>().c_str());
    std::printf("backends:\n");
    for (const auto& b : j["backends"]) {
      std::printf("  %s %s%s: %s (e.g. %s)\n", b["kind"].get<std::string>().c_str(),
                  b["scheme"].get<std::string>().c_str(),
                  b.contains("protocol") ? ("/" + b["protocol"].get<std::string>()).c_str() : "",
                  b["summary"].get<std::string>().c_str(), b["example"].get<std::string>().c_str());
      if (!show_capabilities_) continue;
      for (const auto& c : b["capabilities"]) {
        std::string range;
        if (c.contains("range"))
          range = fmt::format(" [{:g}, {:g}]", c["range"][0].get<double>(), c["range"][1].get<double>());
        if (c.contains("choices"))
          range = fmt::format(" {{{}}}", fmt::join(c["choices"].get<std::vector<std::string>>(), "|"));
        std::printf("      %-18s %-6s%s%s default %s: %s\n", c["key"].get<std::string>().c_str(),
                    c["type"].get<std::string>().c_str(),
                    c.contains("unit") ? (" " + c["unit"].get<std::string>()).c_str() : "", range.c_str(),
                    c.contains("default") ? c["default"].get<std::string>().c_str() : "-",
                    c["description"].get<std::string>().c_str());
      }
    }
    return Status::Ok();
  }

 private:
  bool show_capabilities_ = false;
  bool all_usb_ = false;
};

}  // namespace
std::unique_ptr<Command> MakeDevicesCommand() { return std::make_unique<DevicesCommand>(); }
}  // namespace umbra::tools
