#include <filesystem>
#include <iostream>
#include <memory>

#include "app/commands.hpp"
#include "backend/context.hpp"
#include "backend/device.hpp"
#include "conformance/conformance.hpp"
#include "data/atomic_file.hpp"

namespace gesturecl::app {

int run_conformance(const GlobalOptions& global, const ConformanceArgs& args) {
  // A --json whose folder does not exist fails now, not after the whole run.
  if (!args.json.empty()) {
    const std::filesystem::path parent = std::filesystem::path(args.json).parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
      std::cerr << "gesturecl: error: " << args.json << ": cannot write the report there (no folder "
                << parent.string() << ")\n";
      return 1;
    }
  }
  Context ctx(select_device_from_env(global.device));
  // The peer for the time column: the first PoCL device, unless it is the device under test.
  std::unique_ptr<Context> peer;
  if (!args.no_peer) {
    for (const DeviceInfo& d : list_devices()) {
      if (d.platform_name != "Portable Computing Language") continue;
      if (d.device() != ctx.device().device()) peer = std::make_unique<Context>(d);
      break;
    }
  }
  std::cerr << "conformance: " << ctx.device().label() << (args.quick ? ", quick" : ", full")
            << (peer ? ", timed against " + peer->device().label() : std::string()) << "\n";
  const conformance::Report report =
      conformance::run(ctx, args.quick, peer.get(), &std::cerr, args.families);
  std::cout << conformance::format_report(report);
  if (!args.json.empty()) {
    data::write_file_atomic(args.json, conformance::report_json(report));
    std::cerr << "conformance: wrote " << args.json << "\n";
  }
  return report.pass() ? 0 : 1;
}

}  // namespace gesturecl::app
