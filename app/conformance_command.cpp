#include <filesystem>
#include <iostream>
#include <memory>

#include "app/command.hpp"
#include "backend/context.hpp"
#include "backend/device.hpp"
#include "conformance/conformance.hpp"
#include "io/atomic_file.hpp"

namespace gesturecl::app {

namespace {

struct ConformanceArgs {
  bool quick = false;
  bool no_peer = false;               // skip the PoCL time comparison
  std::string json;                   // write the report here as JSON too
  std::vector<std::string> families;  // only these (empty: all)
};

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
  const DeviceInfo device = select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  // The peer for the time column: the first PoCL device, unless it is the device under test.
  std::unique_ptr<Context> peer;
  if (!args.no_peer) {
    for (const DeviceInfo& d : list_devices()) {
      if (d.platform_name != "Portable Computing Language") continue;
      if (d.device() != ctx.device().device()) peer = std::make_unique<Context>(d, device_tuning(d, false));
      break;
    }
  }
  if (!global.quiet) {
    std::cerr << "conformance: " << ctx.device().label() << (args.quick ? ", quick" : ", full")
              << (peer ? ", timed against " + peer->device().label() : std::string()) << "\n";
  }
  const conformance::Report report =
      conformance::run(ctx, args.quick, peer.get(), global.quiet ? nullptr : &std::cerr, args.families);
  std::cout << conformance::format_report(report);
  if (!args.json.empty()) {
    io::write_file_atomic(args.json, conformance::report_json(report));
    std::cerr << "conformance: wrote " << args.json << "\n";
  }
  return report.pass() ? 0 : 1;
}

}  // namespace

Command add_conformance_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand("conformance", "Check every kernel family, forward and backward, against the host "
                                                    "references on the selected device, and time it against PoCL");
  auto args = std::make_shared<ConformanceArgs>();
  sub->add_flag("--quick", args->quick, "odd shapes only (seconds); without it the paper's sizes too");
  sub->add_option("--json", args->json, "also write the report as JSON to this file")->check(kNonEmptyPath);
  sub->add_option("--family", args->families,
                  "only these families (gemm, lstm, bilstm, gru, minibatch, dense, batchnorm, softmax, losses, "
                  "sequence, optimizers, reductions); repeatable");
  sub->add_flag("--no-peer", args->no_peer, "do not run the same work on the first PoCL device for the time column");
  return {sub, [&global, args] { return run_conformance(global, *args); }, true};
}

}  // namespace gesturecl::app
