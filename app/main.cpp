// gesturecl: speech to co-speech gesture motion, trained and run with OpenCL kernels.
// This file builds the root of the command line, lets each app/<name>_command.cpp register its
// subcommand, and speaks for all of them: one usage error line ("gesturecl: error: ...", exit 2)
// that names the bad word, global options before or after the subcommand, and one line for
// every failure of the work (exit 1).
#include <algorithm>
#include <charconv>
#include <iostream>
#include <new>
#include <regex>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "app/command.hpp"
#include "backend/error.hpp"
#include "backend/program_cache.hpp"
#include "backend/verbosity.hpp"
#include "io/atomic_file.hpp"
#include "io/text.hpp"
#include "tune/tuning_file.hpp"

#ifndef GESTURECL_VERSION
#define GESTURECL_VERSION "unknown"
#endif

namespace gesturecl::app {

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

const CLI::Validator kNonEmptyPath(
    [](std::string& text) -> std::string { return text.empty() ? "is empty; give a path" : ""; }, "PATH");

std::uint64_t seed_value(const std::string& checked_text) {
  std::uint64_t v = 0;
  std::from_chars(checked_text.data(), checked_text.data() + checked_text.size(), v);  // checked by kSeed
  return v;
}

Tuning device_tuning(const DeviceInfo& device, bool selected) {
  tune::TuningChoice choice = tune::find_tuning(device, selected);
  if (verbosity() == Verbosity::Verbose) {
    std::cerr << "[gesturecl] tuning: " << choice.why << "\n";
    // Every command that builds kernels comes through here: where its programs are cached.
    if (selected) std::cerr << "[gesturecl] program cache: " << ProgramCache::from_env().describe() << "\n";
  }
  return std::move(choice.tuning);
}

namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Edit distance, for "did you mean".
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// "; did you mean 'X'?" for the closest candidate within a few edits, else "".
std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = distance(word, c);
    const bool prefix = word.size() >= 3 && c.compare(0, word.size(), word) == 0;
    if (prefix || d < best_d) {
      best = c;
      best_d = prefix ? 0 : d;
    }
  }
  return best.empty() ? "" : "; did you mean '" + best + "'?";
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

bool is_option_word(const std::string& a) {
  if (a.size() < 2 || a[0] != '-') return false;
  // A negative number is a value, not an option.
  return !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.');
}

// The root's own options, which may stand anywhere: they move to before the subcommand, where
// CLI11 reads them. Returns argv reordered; checks the subcommand's name and its options'
// names, so that the first error names the bad word (CLI11 would report a missing required
// positional first: `generate --bogus` as "model is required").
std::vector<std::string> check_and_reorder(CLI::App& cli, int argc, char** argv) {
  const std::vector<std::string> with_value = {"--device"};
  const std::vector<std::string> flags = {"--quiet", "--verbose"};
  std::vector<std::string> global, rest;
  bool literal = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (literal) {
      rest.push_back(a);
      continue;
    }
    if (a == "--") {
      literal = true;
      rest.push_back(a);
      continue;
    }
    const std::string name = a.substr(0, a.find('='));
    if (std::find(flags.begin(), flags.end(), a) != flags.end()) {
      global.push_back(a);
    } else if (std::find(with_value.begin(), with_value.end(), name) != with_value.end()) {
      global.push_back(a);
      if (a.find('=') == std::string::npos) {
        if (i + 1 >= argc) throw UsageError(a + " needs a value");
        global.push_back(argv[++i]);
      }
    } else {
      rest.push_back(a);
    }
  }
  const std::vector<CLI::App*> subs = cli.get_subcommands([](const CLI::App*) { return true; });
  std::vector<std::string> names;
  for (const CLI::App* s : subs) names.push_back(s->get_name());
  const auto help_or_version = [](const std::string& a) { return a == "-h" || a == "--help" || a == "--version"; };
  std::size_t at = 0;
  while (at < rest.size() && help_or_version(rest[at])) ++at;
  if (at < rest.size() && rest[at] != "--") {
    const std::string& word = rest[at];
    if (is_option_word(word)) throw UsageError("unknown option '" + word + "'" + closest(word, {"--device", "--quiet", "--verbose", "--help", "--version"}));
    CLI::App* sub = nullptr;
    for (CLI::App* s : subs)
      if (s->get_name() == word) sub = s;
    if (sub == nullptr) throw UsageError("unknown command '" + word + "'" + closest(word, names) + " (the commands: " + joined(names) + ")");
    // The subcommand's options.
    std::vector<std::string> known;
    for (const CLI::Option* o : sub->get_options()) {
      for (const std::string& l : o->get_lnames()) known.push_back("--" + l);
      for (const std::string& s : o->get_snames()) known.push_back("-" + s);
    }
    for (std::size_t i = at + 1; i < rest.size(); ++i) {
      const std::string& a = rest[i];
      if (a == "--") break;
      if (!is_option_word(a)) continue;
      const bool long_form = a.compare(0, 2, "--") == 0;
      const std::string name = long_form ? a.substr(0, a.find('=')) : a.substr(0, 2);
      const CLI::Option* o = sub->get_option_no_throw(name);
      if (o == nullptr) {
        if (sub->get_allow_extras()) continue;  // bench: Google Benchmark's own flags
        throw UsageError(sub->get_name() + ": unknown option '" + name + "'" + closest(name, known) +
                         " (gesturecl " + sub->get_name() + " --help lists them)");
      }
      const bool attached = long_form ? a.find('=') != std::string::npos : a.size() > 2;
      if (o->get_items_expected_min() > 0 && !attached) ++i;  // its value may look like an option ("-1")
    }
  }
  std::vector<std::string> out = global;
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

int run(int argc, char** argv) {
  CLI::App cli{"gesturecl: speech-driven 3D gesture generation with multi-objective adversarial training (Ferstl, "
               "Neff, McDonnell 2019), computed in OpenCL kernels"};
  cli.set_version_flag("--version", "gesturecl " GESTURECL_VERSION);
  cli.require_subcommand(1);
  GlobalOptions global;
  cli.add_option("--device", global.device,
                 "OpenCL device: an index (1), platform:device (0:1) or part of a platform or device name or version "
                 "(pocl, rusticl, nvidia) or a type (gpu, cpu); default $GESTURECL_DEVICE, then a real device before a "
                 "simulator, GPU before CPU, fp64, then by name (gesturecl devices says which and why)")
      ->envname("GESTURECL_DEVICE");
  cli.add_flag("--quiet", global.quiet, "no progress lines: only results, warnings and errors");
  cli.add_flag("--verbose", global.verbose, "also the kernel builds (each program, its options, time and build log)");
  cli.footer("Global options work before or after the command. Every command and flag: docs/commands.md.");

  const std::vector<Command> commands = {
      add_devices_command(cli, global),  add_smoke_command(cli, global),   add_conformance_command(cli, global),
      add_bench_command(cli, global),    add_init_command(cli, global),    add_inspect_command(cli, global),
      add_prepare_command(cli, global),  add_synth_command(cli, global),   add_train_command(cli, global),
      add_generate_command(cli, global), add_eval_command(cli, global),    add_view_command(cli, global),
      add_render_command(cli, global),   add_tune_command(cli, global)};

  try {
    const std::vector<std::string> args = check_and_reorder(cli, argc, argv);
    std::vector<const char*> ordered{argv[0]};
    for (const std::string& a : args) ordered.push_back(a.c_str());
    cli.parse(static_cast<int>(ordered.size()), ordered.data());
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string where;
    for (const CLI::App* s : cli.get_subcommands()) where = s->get_name();
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    if (what == "A subcommand is required") what = "no command given (gesturecl --help lists them)";
    // CLI11's "--json: 1 required TEXT:PATH missing" as a person would say it.
    static const std::regex missing_value(R"(^(\S+): \d+ required (\S+) missing$)");
    what = std::regex_replace(what, missing_value, "$1 needs a value ($2)");
    std::cerr << "gesturecl: error: " << (where.empty() ? "" : where + ": ") << what
              << (where.empty() ? "" : " (gesturecl " + where + " --help)") << "\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << "gesturecl: error: " << e.what() << "\n";
    return 2;
  }
  if (global.quiet && global.verbose) {
    std::cerr << "gesturecl: error: --quiet and --verbose together\n";
    return 2;
  }
  set_verbosity(global.quiet ? Verbosity::Quiet : global.verbose ? Verbosity::Verbose : Verbosity::Normal);
  // An interrupted write leaves no PATH.tmp behind (io/atomic_file.hpp).
  io::install_interrupt_cleanup();
  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    // --quiet silences the progress of the commands that write files; a report is their result.
    std::streambuf* saved = nullptr;
    if (global.quiet && !c.report) saved = std::cout.rdbuf(nullptr);
    struct Restore {
      std::streambuf* s;
      ~Restore() {
        if (s) std::cout.rdbuf(s);
      }
    } restore{saved};
    return c.run();
  }
  return 0;
}

}  // namespace
}  // namespace gesturecl::app

int main(int argc, char** argv) {
  using gesturecl::BackendError;
  try {
    return gesturecl::app::run(argc, argv);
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
    std::cerr << "gesturecl: error: a JSON document is not what was expected (" << gesturecl::io::untagged(e.what())
              << ")\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "gesturecl: error: " << e.what() << "\n";
    return 1;
  }
}
