// `gesturecl generate MODEL SPEECH -o OUT [--format F] [--fps 100|20] [--allow-narrowband]`:
// a trained model's motion for a speech recording (eval/generate.hpp), written in one of the
// formats of data/motion_export.hpp, with the speech length, the frames and the real-time factor.
//
// `gesturecl generate MODEL - --stream [--raw ENC --rate HZ --channels N] [--format csv|jsonl]`:
// the same motion as the speech arrives (eval/stream.hpp): speech read from standard input (or
// a pipe or file) as it comes, each frame written to standard output as soon as it is final;
// the report goes to standard error, as standard output is the motion.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "app/command.hpp"
#include "backend/verbosity.hpp"
#include "config/model_skeleton.hpp"
#include "data/audio_stream.hpp"
#include "data/dataset.hpp"
#include "data/motion_export.hpp"
#include "eval/generate.hpp"
#include "eval/stream.hpp"

namespace gesturecl::app {

namespace {

struct GenerateArgs {
  std::string model, speech, output, format;
  int fps = 100;
  bool allow_narrowband = false;
  bool stream = false;
  std::string raw;
  int rate = 16000, channels = 1;
  double chunk_ms = 10;
};

data::MotionMeta model_meta(const eval::Model& model) {
  data::MotionMeta meta;
  meta.parents = config::model_joint_parents();
  meta.bone_lengths = model.bone_lengths;  // the training skeleton's, when the model records them
  return meta;
}

std::vector<std::string> joint_names() {
  return std::vector<std::string>(config::model_joint_names().begin(), config::model_joint_names().end());
}

int run_generate(const GlobalOptions& global, const GenerateArgs& args) {
  const data::MotionFormat format = data::motion_format(args.format, args.output);
  const DeviceInfo device = select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  const auto t0 = std::chrono::steady_clock::now();
  eval::Model model = eval::load_model(ctx, args.model);
  eval::GenerateOptions o;
  o.fps = args.fps;
  o.allow_narrowband = args.allow_narrowband;
  const eval::Generated g = eval::generate_motion(ctx, model, args.speech, o);
  for (const std::string& w : g.warnings) std::cerr << "gesturecl: warning: " << w << "\n";
  data::write_motion(args.output, format, joint_names(), g.positions, g.frames, g.fps, model_meta(model));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << std::fixed << std::setprecision(2) << "generate: " << args.speech << ": " << g.speech_seconds
            << " s of speech -> " << g.frames << " frames at " << int(g.fps) << " fps ("
            << data::motion_format_name(format) << ", cm) -> " << args.output << " in " << secs
            << " s on " << ctx.device().device_name << ", real-time factor " << std::setprecision(4)
            << secs / g.speech_seconds << "\n";
  return 0;
}

// Standard output directly (std::cout is silenced under --quiet; the motion is the result).
void write_stdout(const std::string& text) {
  if (text.empty()) return;
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) {
    throw std::runtime_error("standard output: cannot write the motion (closed or full)");
  }
}

int run_stream(const GlobalOptions& global, const GenerateArgs& args) {
  const data::MotionFormat format = data::motion_format(args.format.empty() ? "csv" : args.format, "");
  if (format != data::MotionFormat::Csv && format != data::MotionFormat::JsonLines) {
    throw data::DataError(std::string("--stream writes csv or jsonl, not ") + data::motion_format_name(format));
  }
  const DeviceInfo device = select_device_from_env(global.device);
  Context ctx(device, device_tuning(device));
  eval::Model model = eval::load_model(ctx, args.model);
  const config::FeatureConfig& fc = model.config.features;
  std::optional<data::RawPcm> raw;
  if (!args.raw.empty()) raw = data::RawPcm{data::raw_encoding(args.raw), args.rate, args.channels};
  data::AudioStream in(args.speech, raw, fc.sample_rate);
  const std::string narrow = data::narrowband_problem(in.name(), in.source_rate(), fc);
  if (!narrow.empty()) {
    if (!args.allow_narrowband) throw data::DataError(narrow + " (--allow-narrowband to use it anyway)");
    std::cerr << "gesturecl: warning: " << narrow << "\n";
  }
  eval::GenerationStream gen(ctx, model, args.fps, in.name());
  std::ostringstream text;
  data::MotionLineWriter writer(text, format, joint_names(), args.fps, model_meta(model));
  write_stdout(text.str());
  // One piece: chunk_ms of the source (at least one sample).
  const size_t piece = std::max<size_t>(1, size_t(args.chunk_ms * in.source_rate() / 1000.0 + 0.5));
  std::vector<float> samples, frames;
  std::vector<double> latency;  // seconds from a piece's arrival to its frames written, per piece that gave frames
  const auto t0 = std::chrono::steady_clock::now();
  double busy = 0;
  bool more = true;
  while (more) {
    samples.clear();
    more = in.read(piece, samples);
    const auto arrived = std::chrono::steady_clock::now();
    gen.push(samples.data(), samples.size());
    if (!more) gen.finish();
    frames.clear();
    const int n = gen.take(frames);
    if (n > 0) {
      text.str("");
      writer.rows(frames.data(), n);
      write_stdout(text.str());
    }
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - arrived).count();
    busy += spent;
    if (n > 0) latency.push_back(spent);
  }
  if (gen.samples() == 0) throw data::DataError(in.name() + ": no audio (the stream ended before its first sample)");
  const double speech = double(in.source_frames()) / in.source_rate();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (verbosity() != Verbosity::Quiet) {
    std::sort(latency.begin(), latency.end());
    const double median = latency.empty() ? 0 : latency[latency.size() / 2], worst = latency.empty() ? 0 : latency.back();
    std::cerr << std::fixed << std::setprecision(2) << "generate --stream: " << in.name() << ": " << speech
              << " s of speech at " << in.source_rate() << " Hz -> " << gen.frames_out() << " frames at " << args.fps
              << " fps (" << data::motion_format_name(format) << ", cm) in " << wall << " s on "
              << ctx.device().device_name << "; compute " << std::setprecision(4) << busy / std::max(speech, 1e-9)
              << " x real time, " << std::setprecision(1) << median * 1e3 << " ms a piece (worst " << worst * 1e3
              << " ms) after its " << args.chunk_ms << " ms arrive; each frame waits for "
              << std::setprecision(0) << gen.lookahead_seconds() * 1e3 << " ms of speech after its instant\n";
  }
  return 0;
}

}  // namespace

Command add_generate_command(CLI::App& cli, const GlobalOptions& global) {
  CLI::App* sub = cli.add_subcommand("generate", "Generate gesture motion for a speech recording with a trained model: "
                                                 "the 21 joints in cm at 100 or 20 fps as BVH, CSV, JSON or NPY, or "
                                                 "(--stream) as the speech arrives");
  auto args = std::make_shared<GenerateArgs>();
  sub->add_option("model", args->model, "a run's model.safetensors, or the run folder")->required()->check(CLI::ExistingPath);
  sub->add_option("speech", args->speech, "speech: WAV or FLAC, any rate and channel count, any length; with --stream, "
                                          "- (standard input), a pipe or a file")
      ->required()
      ->check(CLI::Validator([](std::string& s) { return s == "-" ? std::string() : CLI::ExistingFile(s); }, "FILE or -"));
  sub->add_option("-o,--output", args->output, "motion file to write (with --stream: standard output)")->check(kNonEmptyPath);
  sub->add_option("--format", args->format, "bvh (joint rotations on a skeleton), points-bvh (the joints as points), csv, "
                                            "json, jsonl (JSON lines: a header line, then a line per frame), npy or "
                                            "genea-npy (a plain (frames, 63) array) (default: by the output's extension; "
                                            "with --stream csv or jsonl, default csv)")
      ->check(CLI::IsMember({"bvh", "points-bvh", "csv", "json", "jsonl", "npy", "genea-npy"}));
  sub->add_option("--fps", args->fps, "100 (the one 20 fps motion through a Catmull-Rom spline, passing through its "
                                      "frames) or 20 (default 100)")
      ->check(CLI::IsMember({100, 20}));
  sub->add_flag("--allow-narrowband", args->allow_narrowband,
                "accept speech recorded below 16 kHz (its top mel filters are empty; warned)");
  CLI::Option* stream = sub->add_flag("--stream", args->stream,
                                      "read the speech as it arrives and write each frame to standard output as soon as "
                                      "it is final (csv or jsonl), the same frames as without --stream");
  sub->add_option("--raw", args->raw, "with --stream: the speech is headerless PCM in this encoding: s16le, s32le or "
                                      "f32le (default: a WAV stream, its header says)")
      ->check(CLI::IsMember({"s16le", "s32le", "f32le"}))
      ->needs(stream);
  sub->add_option("--rate", args->rate, "with --raw: its sample rate in Hz (default 16000)")
      ->check(CLI::Range(data::kMinSampleRate, data::kMaxSampleRate))
      ->needs(stream);
  sub->add_option("--channels", args->channels, "with --raw: its channels, interleaved, mixed to mono (default 1)")
      ->check(CLI::Range(1, data::kMaxChannels))
      ->needs(stream);
  sub->add_option("--chunk-ms", args->chunk_ms, "with --stream: the speech read before each computation, in ms "
                                                "(default 10, a feature frame)")
      ->check(CLI::Range(1.0, 10000.0))
      ->needs(stream);
  sub->parse_complete_callback([args] {
    if (args->stream) {
      if (!args->output.empty() && args->output != "-")
        throw CLI::ValidationError("--output", "--stream writes to standard output (redirect it: > FILE)");
    } else {
      if (args->output.empty()) throw CLI::RequiredError("--output (or --stream)");
      if (args->speech == "-") throw CLI::ValidationError("speech", "- (standard input) needs --stream");
    }
  });
  return {sub, [&global, args] { return args->stream ? run_stream(global, *args) : run_generate(global, *args); }, false};
}

}  // namespace gesturecl::app
