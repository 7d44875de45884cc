// gesturecl: speech to co-speech gesture motion, trained and run with OpenCL kernels.
// This file parses the command line and dispatches to app/*_command.cpp.
#include <CLI/CLI.hpp>
#include <charconv>
#include <iostream>
#include <new>
#include <optional>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "backend/error.hpp"
#include "data/atomic_file.hpp"

#ifndef GESTURECL_VERSION
#define GESTURECL_VERSION "unknown"
#endif

namespace {

// A seed: a decimal integer in [0, 2^64). "-1" (which would wrap), "" (which would become 0),
// a value past 2^64 (which would saturate), "1.5" and "0x10" are refused.
const CLI::Validator kSeed(
    [](std::string& text) -> std::string {
      std::uint64_t v = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (text.empty()) return "is empty; give a decimal integer in [0, 2^64)";
      if (ec == std::errc::result_out_of_range) return "'" + text + "' is not below 2^64";
      if (ec != std::errc() || end != text.data() + text.size())
        return "'" + text + "' is not a decimal integer in [0, 2^64)";
      return "";
    },
    "SEED");

// An output path must name something: -o '' would write into the current folder.
const CLI::Validator kNonEmptyPath(
    [](std::string& text) -> std::string { return text.empty() ? "is empty; give a path" : ""; }, "PATH");

std::uint64_t seed_value(const std::string& text) {
  std::uint64_t v = 0;
  std::from_chars(text.data(), text.data() + text.size(), v);  // checked by kSeed
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace gesturecl;
  CLI::App cli{"gesturecl: speech-driven 3D gesture generation with multi-objective adversarial "
               "training (Ferstl, Neff, McDonnell 2019), computed in OpenCL kernels"};
  cli.set_version_flag("--version", "gesturecl " GESTURECL_VERSION);
  cli.require_subcommand(1);

  app::GlobalOptions global;
  cli.add_option("--device", global.device,
                 "OpenCL device: an index (1), platform:device (0:1) or part of a platform or "
                 "device name or version (pocl, rusticl, nvidia) or a type (gpu, cpu); default $GESTURECL_DEVICE, "
                 "then a real device before a simulator, GPU before CPU, fp64, then by name "
                 "(gesturecl devices says which and why)")
      ->envname("GESTURECL_DEVICE");

  CLI::App* devices = cli.add_subcommand("devices", "List every OpenCL platform and device, and "
                                                    "which one is selected");
  CLI::App* smoke = cli.add_subcommand("smoke", "Run a tiny kernel on the selected device and "
                                                "check its result against the host");
  int smoke_count = 1025;
  smoke->add_option("-n,--count", smoke_count, "number of floats")->check(CLI::Range(1, 1 << 26));

  CLI::App* conformance = cli.add_subcommand(
      "conformance", "Check every kernel family, forward and backward, against the host "
                     "references on the selected device, and time it against PoCL");
  app::ConformanceArgs conformance_args;
  conformance->add_flag("--quick", conformance_args.quick,
                        "odd shapes only (seconds); without it the paper's sizes too");
  conformance->add_option("--json", conformance_args.json, "also write the report as JSON to this file")
      ->check(kNonEmptyPath);
  conformance->add_option("--family", conformance_args.families,
                          "only these families (gemm, lstm, bilstm, gru, minibatch, dense, batchnorm, "
                          "softmax, losses, sequence, optimizers, reductions); repeatable");
  conformance->add_flag("--no-peer", conformance_args.no_peer,
                        "do not run the same work on the first PoCL device for the time column");

  CLI::App* bench = cli.add_subcommand(
      "bench", "Run the kernel benchmarks beside their peers (oneDNN, Eigen); extra arguments "
               "go to Google Benchmark, e.g. --benchmark_filter=lstm");
  bool bench_short = false;
  std::vector<std::string> bench_args;
  bench->add_flag("--short", bench_short, "a subset with few iterations (under 3 minutes on 2 cores)");
  bench->allow_extras();

  CLI::App* init = cli.add_subcommand(
      "init", "Build the six networks of a config, initialise them as Keras does from a seed, "
              "and save them as a checkpoint (stage \"init\")");
  std::string init_output, init_config;
  std::string init_seed;
  init->add_option("-o,--output", init_output, "checkpoint to write (.safetensors)")->required()->check(kNonEmptyPath);
  init->add_option("-c,--config", init_config, "TOML config (default: the built-in paper settings, "
                                               "configs/paper.toml)")->check(CLI::ExistingFile);
  init->add_option("--seed", init_seed, "initialisation seed, an integer in [0, 2^64) (default: the config's [model] seed)")
      ->check(kSeed);
  std::string init_dataset;
  init->add_option("--dataset", init_dataset, "a prepared dataset (gesturecl prepare): its normalisation "
                                              "statistics go into the checkpoint")
      ->check(CLI::ExistingDirectory);

  CLI::App* inspect = cli.add_subcommand(
      "inspect", "Print a checkpoint's metadata and, per network, its layers and parameter counts");
  std::string inspect_path;
  bool inspect_config = false;
  inspect->add_option("checkpoint", inspect_path, "checkpoint (.safetensors)")->required()->check(CLI::ExistingFile);
  inspect->add_flag("--config", inspect_config, "print the stored config in full");

  CLI::App* prepare = cli.add_subcommand(
      "prepare", "Extract speech features, model joints and phase labels of every take of a dataset "
                 "folder (NAME.wav + NAME.bvh/.fbx [+ NAME.tsv/.eaf/.anvil]) into a training cache");
  std::string prepare_dir, prepare_out, prepare_config, prepare_map;
  prepare->add_option("data_dir", prepare_dir, "dataset folder")->required()->check(CLI::ExistingDirectory);
  prepare->add_option("-o,--output", prepare_out, "cache folder to write")->required()->check(kNonEmptyPath);
  prepare->add_option("-c,--config", prepare_config, "TOML config (default: the built-in paper settings)")
      ->check(CLI::ExistingFile);
  prepare->add_option("--joint-map", prepare_map, "joint map: a name (configs/joint_maps/NAME.toml) or a .toml "
                                                  "path (default: the config's [data] joint_map)");

  CLI::App* synth = cli.add_subcommand(
      "synth", "Write a synthetic speech-gesture corpus (espeak-ng speech, procedural gestures timed "
               "by its prosody): per take a WAV, a 120 fps BVH and a phase TSV");
  std::string synth_out;
  double synth_minutes = 10, synth_take = 60;
  std::string synth_seed = "1";
  synth->add_option("-o,--output", synth_out, "folder to write")->required()->check(kNonEmptyPath);
  synth->add_option("--minutes", synth_minutes, "length of the corpus in minutes (default 10)")
      ->check(CLI::Range(0.05, 10000.0));
  synth->add_option("--seed", synth_seed, "seed, an integer in [0, 2^64): the same seed and length give the same "
                                          "files (default 1)")->check(kSeed);
  synth->add_option("--take-seconds", synth_take, "length of a take in seconds (default 60)")
      ->check(CLI::Range(5.0, 3600.0));

  CLI::App* train = cli.add_subcommand(
      "train", "Train the model on a prepared dataset with the paper's schedule: classifier, generator "
               "pretraining, phase and motion discriminator pretraining, adversarial training; under mpirun -np N, "
               "data-parallel on N ranks, one device each");
  app::TrainArgs train_args;
  train->add_option("cache", train_args.cache, "a prepared dataset (gesturecl prepare)")->required()->check(CLI::ExistingDirectory);
  train->add_option("-o,--output", train_args.run_dir, "run folder to write (checkpoints, history, metrics, model)")->required()->check(kNonEmptyPath);
  train->add_option("-c,--config", train_args.config, "TOML config (default: the built-in paper settings)")->check(CLI::ExistingFile);
  train->add_option("--stages", train_args.stages, "comma-separated stages to run, in schedule order: classifier, "
                                                   "pretrain, phase_pretrain, motion_pretrain, adversarial (default all)");
  train->add_option("--without", train_args.without, "comma-separated discriminators to drop from eq. 3 (phase, motion, "
                                                     "minibatch, displacement); the other weights renormalise");
  train->add_flag("--mse-only", train_args.mse_only, "stop after generator pretraining; its generator is the final model");
  train->add_flag("--resume", train_args.resume, "continue from the run folder's last checkpoint (same config)");

  CLI::App* generate = cli.add_subcommand(
      "generate", "Generate gesture motion for a speech recording with a trained model: joint positions "
                  "(cm) at 100 or 20 fps as BVH, CSV, JSON or NPY");
  app::GenerateArgs gen_args;
  generate->add_option("model", gen_args.model, "a run's model.safetensors, or the run folder")->required()
      ->check(CLI::ExistingPath);
  generate->add_option("speech", gen_args.speech, "speech: WAV or FLAC, any rate and channel count, any length")
      ->required()->check(CLI::ExistingFile);
  generate->add_option("-o,--output", gen_args.output, "motion file to write")->required()->check(kNonEmptyPath);
  generate->add_option("--format", gen_args.format, "bvh (joint rotations on a skeleton), points-bvh (the joints as points), csv, json, npy or genea-npy (a plain (frames, 63) array) (default: the output's extension)")
      ->check(CLI::IsMember({"bvh", "points-bvh", "csv", "json", "npy", "genea-npy"}));
  generate->add_option("--fps", gen_args.fps, "100 (the one 20 fps motion through a Catmull-Rom spline, passing through its frames) or 20 (default 100)")
      ->check(CLI::IsMember({100, 20}));
  generate->add_flag("--allow-narrowband", gen_args.allow_narrowband,
                     "accept speech recorded below 16 kHz (its top mel filters are empty; warned)");

  CLI::App* eval = cli.add_subcommand(
      "eval", "Measure a finished run on held-out data: classifier F1 (Table 2), discriminator accuracies, "
              "generated vs real motion on windows (spread, velocity and acceleration histograms, jerk, eq. 4 and 5), "
              "phase structure, a kinematic Fréchet distance; and the output view: whole held-out sequences "
              "through generate's path at 100 and 20 fps (kinematics, GENEA measures, beats, phases)");
  app::EvalArgs eval_args;
  eval->add_option("run_dir", eval_args.run_dir, "a run folder of gesturecl train")->required()->check(CLI::ExistingDirectory);
  eval->add_option("--data", eval_args.cache, "the prepared dataset (default: the one the run was trained on)")
      ->check(CLI::ExistingDirectory);
  eval->add_option("--split", eval_args.split, "validation (default: the held-out segments) or all")
      ->check(CLI::IsMember({"validation", "all"}));
  eval->add_option("--json", eval_args.json, "also write the report as JSON here")->check(kNonEmptyPath);
  eval->add_option("--plots", eval_args.plots, "also draw the training curves and the velocity histograms as PNGs "
                                               "into this folder (matplotlib, scripts/plots.py)")->check(kNonEmptyPath);

  CLI::App* view = cli.add_subcommand(
      "view", "Write one self-contained HTML page that plays motions side by side as 3D skeletons (three.js, "
              "inlined), in sync with the speech, with play/pause, a timeline and the current phase label");
  app::ViewArgs view_args;
  view->add_option("motions", view_args.motions, "motion files (BVH, FBX; CSV, JSON, NPY as generate writes them): "
                                                 "generated ones as they are, others through the joint map")->required()->check(CLI::ExistingFile);
  view->add_option("--audio", view_args.audio, "the speech to play with them (WAV, FLAC)")->check(CLI::ExistingFile);
  view->add_option("--phases", view_args.phases, "phase annotation (TSV, ELAN .eaf, ANVIL) whose label is shown")
      ->check(CLI::ExistingFile);
  view->add_option("--joint-map", view_args.joint_map, "joint map for files without the model's joint names "
                                                       "(default: the config's [data] joint_map)");
  view->add_option("-o,--output", view_args.output, "the HTML page to write")->required()->check(kNonEmptyPath);

  CLI::App* render = cli.add_subcommand(
      "render", "Draw motions side by side as skeletons (front view, matplotlib) into an MP4 video (H.264) with the "
                "speech (AAC), encoded by ffmpeg, with a progress line");
  app::RenderArgs render_args;
  render->add_option("motions", render_args.motions, "motion files, as view reads them (BVH, FBX; CSV, JSON, NPY as "
                                                     "generate writes them)")->required()->check(CLI::ExistingFile);
  render->add_option("--audio", render_args.audio, "the speech to put in the video (WAV, FLAC)")->check(CLI::ExistingFile);
  render->add_option("--fps", render_args.fps, "frames a second of the video (default: the motions' lowest rate; "
                                               "at most that)");
  render->add_option("--joint-map", render_args.joint_map, "joint map for files without the model's joint names "
                                                           "(default: the config's [data] joint_map)");
  render->add_option("--probe", render_args.probe, "test hook: write OUT.probe.json with every joint's pixel "
                                                   "position in the frame at this time (seconds)");
  render->add_option("-o,--output", render_args.output, "the MP4 video to write")->required()->check(kNonEmptyPath);

  CLI11_PARSE(cli, argc, argv);
  // An interrupted write leaves no PATH.tmp behind (data/atomic_file.hpp).
  data::install_interrupt_cleanup();
  if (*bench) bench_args = bench->remaining();
  try {
    if (*devices) return app::run_devices(global);
    if (*smoke) return app::run_smoke(global, smoke_count);
    if (*bench) return app::run_bench(global, bench_short, bench_args);
    if (*conformance) return app::run_conformance(global, conformance_args);
    if (*init) return app::run_init(global, init_output, init_config, init_seed.empty() ? std::optional<std::uint64_t>()
                                                                             : seed_value(init_seed), init_dataset);
    if (*inspect) return app::run_inspect(inspect_path, inspect_config);
    if (*generate) return app::run_generate(global, gen_args);
    if (*eval) return app::run_eval(global, eval_args);
    if (*view) return app::run_view(view_args);
    if (*render) return app::run_render(render_args);
    if (*prepare) return app::run_prepare(prepare_dir, prepare_out, prepare_config, prepare_map);
    if (*synth) return app::run_synth(synth_out, synth_minutes, seed_value(synth_seed), synth_take);
    if (*train) return app::run_train(global, train_args);
  } catch (const BackendError& e) {
    std::cerr << "gesturecl: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    // Sizes are bounded before allocating (the readers, the config's caps against the device);
    // what still runs out is the machine's memory.
    std::cerr << "gesturecl: error: out of host memory (std::bad_alloc); the input or the config asks for more "
                 "memory than this machine has\n";
    return 1;
  } catch (const std::length_error& e) {
    // std::vector's own words ("vector::_M_default_append") name no file; every reader bounds
    // its sizes first, so this is a last resort.
    std::cerr << "gesturecl: error: a size taken from the input or the config is too large to allocate (" << e.what()
              << ")\n";
    return 1;
  } catch (const nlohmann::json::exception& e) {
    // Every JSON reader names its file; this is the last resort for one that does not.
    std::cerr << "gesturecl: error: a JSON document is not what was expected (" << e.what() << ")\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "gesturecl: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
