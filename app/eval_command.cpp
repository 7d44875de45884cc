// `gesturecl eval RUN_DIR [--data CACHE] [--split validation|all] [--json OUT]`: a finished run
// measured on held-out data (train/evaluate.hpp): the tables on stdout, the report as JSON.
#include <fstream>
#include <iostream>

#include "app/commands.hpp"
#include "train/evaluate.hpp"

namespace gesturecl::app {

int run_eval(const GlobalOptions& global, const EvalArgs& args) {
  if (args.split != "validation" && args.split != "all")
    throw std::runtime_error("--split must be validation or all, got '" + args.split + "'");
  Context ctx(select_device_from_env(global.device));
  train::EvalOptions o;
  o.cache = args.cache;
  o.all = args.split == "all";
  std::string text;
  const nlohmann::json report = train::evaluate_run(ctx, args.run_dir, o, text);
  std::cout << text;
  if (!args.json.empty()) {
    const std::string tmp = args.json + ".tmp";
    {
      std::ofstream out(tmp);
      out << report.dump(2) << "\n";
      if (!out.flush()) throw std::runtime_error(args.json + ": cannot write");
    }
    if (std::rename(tmp.c_str(), args.json.c_str()) != 0) throw std::runtime_error(args.json + ": cannot write");
    std::cout << "eval: the report -> " << args.json << "\n";
  }
  return 0;
}

}  // namespace gesturecl::app
