#include "backend/fault.hpp"

#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "backend/error.hpp"

namespace gesturecl::fault {

namespace {

struct Spec {
  bool nan = false;
  std::string name;  // the call (or "any"), or the kernel ("" for any) of a nan spec
  long n = 0;        // the N-th match fails
  int error = 0;
  long seen = 0;     // matches so far
  std::string text;  // as given, for the message
};

struct State {
  std::mutex mutex;
  std::vector<Spec> specs;
  bool count = false;
  std::map<std::string, long> calls, launches;
  ~State() {
    if (!count) return;
    std::ostringstream out;
    out << "[gesturecl] GESTURECL_FAULT counts:";
    for (const auto& [k, v] : calls) out << " " << k << "=" << v;
    for (const auto& [k, v] : launches) out << " launch:" << k << "=" << v;
    std::cerr << out.str() << std::endl;
  }
};

State& state() {
  static State s;
  return s;
}

// "clGetKernelInfo(CL_KERNEL_NUM_ARGS)" counts as clGetKernelInfo.
std::string call_name(const char* call) {
  std::string s(call);
  const auto paren = s.find('(');
  return paren == std::string::npos ? s : s.substr(0, paren);
}

int parse_error(const std::string& spec, const std::string& text) {
  for (int code = 0; code >= -1001; --code) {
    const char* name = cl_error_name(code);
    if (text == name && std::string(name) != "CL_UNKNOWN_ERROR") {
      if (code == 0) break;
      return code;
    }
  }
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (!text.empty() && *end == '\0' && v < 0 && v > -10000) return int(v);
  throw BackendError("GESTURECL_FAULT='" + spec + "': '" + text +
                     "' is not an OpenCL error (a CL_ name such as CL_OUT_OF_RESOURCES, or a negative number)");
}

long parse_count(const std::string& spec, const std::string& text) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 1) {
    throw BackendError("GESTURECL_FAULT='" + spec + "': '" + text + "' is not a count from 1");
  }
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

bool g_from_env = [] {
  const char* v = std::getenv("GESTURECL_FAULT");
  if (v == nullptr || *v == '\0') return false;
  try {
    arm(v);
  } catch (const std::exception& e) {
    std::cerr << "gesturecl: error: " << e.what() << "\n";
    std::exit(2);
  }
  return true;
}();

}  // namespace

bool g_armed = false;

void arm(const std::string& specs) {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.specs.clear();
  s.count = false;
  for (const std::string& text : split(specs, ',')) {
    if (text.empty()) continue;
    if (text == "count") {
      s.count = true;
      continue;
    }
    if (text.rfind("kill:", 0) == 0) continue;  // io/atomic_file.cpp's
    const std::vector<std::string> f = split(text, ':');
    Spec spec;
    spec.text = text;
    if (!f.empty() && f[0] == "nan") {
      if (f.size() < 2 || f.size() > 3) {
        throw BackendError("GESTURECL_FAULT='" + text + "': expected nan:N or nan:N:KERNEL");
      }
      spec.nan = true;
      spec.n = parse_count(text, f[1]);
      spec.name = f.size() == 3 ? f[2] : "";
    } else {
      if (f.size() != 3 || f[0].empty()) {
        throw BackendError("GESTURECL_FAULT='" + text +
                           "': expected CALL:N:ERROR (e.g. clEnqueueNDRangeKernel:40:CL_OUT_OF_RESOURCES), "
                           "nan:N[:KERNEL] or count");
      }
      spec.name = f[0];
      spec.n = parse_count(text, f[1]);
      spec.error = parse_error(text, f[2]);
    }
    s.specs.push_back(spec);
  }
  g_armed = s.count || !s.specs.empty();
}

void disarm() { arm(""); }

void on_call(const char* call, const std::string& detail) {
  State& s = state();
  const std::string name = call_name(call);
  int error = 0;
  std::string text;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    if (s.count) ++s.calls[name];
    for (Spec& spec : s.specs) {
      if (spec.nan || (spec.name != "any" && spec.name != name)) continue;
      if (++spec.seen == spec.n && error == 0) {
        error = spec.error;
        text = spec.text;
      }
    }
  }
  if (error != 0) {
    throw ClError(error, call, (detail.empty() ? "" : detail + "; ") + "injected by GESTURECL_FAULT=" + text);
  }
}

bool nan_due(const std::string& kernel) {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.count) ++s.launches[kernel];
  bool due = false;
  for (Spec& spec : s.specs) {
    if (!spec.nan || (!spec.name.empty() && spec.name != kernel)) continue;
    if (++spec.seen == spec.n) due = true;
  }
  return due;
}

}  // namespace gesturecl::fault
