#include "backend/profiling.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "backend/context.hpp"

namespace gesturecl {

bool timestamps_usable(cl_ulong first_start, cl_ulong first_end, cl_ulong second_start,
                       cl_ulong second_end) {
  if (first_start == 0 || first_end == 0 || second_start == 0 || second_end == 0) return false;
  if (first_end < first_start || second_end < second_start) return false;
  if (second_start < first_end) return false;
  return second_end > first_start;
}

double measure_seconds(Context& ctx, const std::function<void()>& work) {
  const cl::CommandQueue& q = ctx.queue();
  if (!ctx.timestamps_usable()) {
    ctx.finish();
    const auto start = std::chrono::steady_clock::now();
    work();
    ctx.finish();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  cl::Event before, after;
  cl_check(q.enqueueMarkerWithWaitList(nullptr, &before), "clEnqueueMarkerWithWaitList");
  work();
  cl_check(q.enqueueMarkerWithWaitList(nullptr, &after), "clEnqueueMarkerWithWaitList");
  return event_seconds(before, after);
}

LaunchProfile::LaunchProfile(Context& ctx, bool by_range) : ctx_(ctx), by_range_(by_range) {
  if (ctx_.launch_profile() != nullptr) throw BackendError("a LaunchProfile is already recording on this context");
  ctx_.set_launch_profile(this);
}

LaunchProfile::~LaunchProfile() {
  if (recording_) ctx_.set_launch_profile(nullptr);
}

void LaunchProfile::record(const std::string& name, const std::array<std::size_t, 3>& global,
                           const cl::Event& event) {
  if (!by_range_) {
    launches_.emplace_back(name, event);
    return;
  }
  launches_.emplace_back(name + " " + std::to_string(global[0]) + "x" + std::to_string(global[1]) + "x" +
                             std::to_string(global[2]),
                         event);
}

LaunchProfile::Summary LaunchProfile::summary() {
  if (recording_) {
    ctx_.set_launch_profile(nullptr);
    recording_ = false;
  }
  ctx_.finish();
  Summary s;
  if (!ctx_.timestamps_usable()) {
    s.timed = false;
    std::map<std::string, Kernel> counts;
    for (const auto& launch : launches_) {
      Kernel& k = counts[launch.first];
      k.name = launch.first;
      ++k.launches;
    }
    for (auto& [name, k] : counts) {
      s.launches += k.launches;
      s.kernels.push_back(k);
    }
    std::sort(s.kernels.begin(), s.kernels.end(),
              [](const Kernel& a, const Kernel& b) { return a.launches > b.launches; });
    return s;
  }
  std::map<std::string, Kernel> by_name;
  std::map<std::string, std::vector<double>> durations;
  cl_ulong first = ~cl_ulong{0}, last = 0;
  for (const auto& [name, event] : launches_) {
    cl_ulong start = 0, end = 0;
    cl_check(event.getProfilingInfo(CL_PROFILING_COMMAND_START, &start), "clGetEventProfilingInfo");
    cl_check(event.getProfilingInfo(CL_PROFILING_COMMAND_END, &end), "clGetEventProfilingInfo");
    Kernel& k = by_name[name];
    k.name = name;
    ++k.launches;
    k.seconds += static_cast<double>(end - start) * 1e-9;
    durations[name].push_back(static_cast<double>(end - start) * 1e-9);
    first = std::min(first, start);
    last = std::max(last, end);
  }
  for (auto& [name, k] : by_name) {
    std::vector<double>& d = durations[name];
    std::sort(d.begin(), d.end());
    k.min_seconds = d.front();
    k.median_seconds = d.size() % 2 ? d[d.size() / 2] : 0.5 * (d[d.size() / 2 - 1] + d[d.size() / 2]);
    s.launches += k.launches;
    s.kernel_seconds += k.seconds;
    s.kernels.push_back(k);
  }
  std::sort(s.kernels.begin(), s.kernels.end(),
            [](const Kernel& a, const Kernel& b) { return a.seconds > b.seconds; });
  if (last > first) s.span_seconds = static_cast<double>(last - first) * 1e-9;
  return s;
}

std::string format_launch_profile(const LaunchProfile::Summary& s, std::size_t max_rows) {
  std::string out;
  char line[256];
  if (!s.timed) {
    out += "  (the driver's profiling timestamps are unusable: launch counts only)\n";
    std::snprintf(line, sizeof line, "  %-34s %9s\n", "kernel", "launches");
    out += line;
    for (std::size_t i = 0; i < s.kernels.size() && i < max_rows; ++i) {
      std::snprintf(line, sizeof line, "  %-34s %9llu\n", s.kernels[i].name.c_str(),
                    static_cast<unsigned long long>(s.kernels[i].launches));
      out += line;
    }
    std::snprintf(line, sizeof line, "  total: %llu launches\n", static_cast<unsigned long long>(s.launches));
    return out + line;
  }
  std::snprintf(line, sizeof line, "  %-34s %9s %10s %7s %10s %10s %10s\n", "kernel", "launches", "ms", "share",
                "us/launch", "median us", "min us");
  out += line;
  std::size_t shown = 0;
  for (const auto& k : s.kernels) {
    if (shown++ == max_rows) {
      std::snprintf(line, sizeof line, "  ... %zu more kernels\n", s.kernels.size() - max_rows);
      out += line;
      break;
    }
    std::snprintf(line, sizeof line, "  %-34s %9llu %10.3f %6.1f%% %10.1f %10.1f %10.1f\n", k.name.c_str(),
                  static_cast<unsigned long long>(k.launches), k.seconds * 1e3,
                  s.kernel_seconds > 0 ? 100.0 * k.seconds / s.kernel_seconds : 0.0,
                  k.launches ? k.seconds * 1e6 / double(k.launches) : 0.0, k.median_seconds * 1e6,
                  k.min_seconds * 1e6);
    out += line;
  }
  const double between = std::max(0.0, s.span_seconds - s.kernel_seconds);
  std::snprintf(line, sizeof line,
                "  total: %llu launches, %.3f ms in kernels, %.3f ms span, %.3f ms between launches "
                "(%.1f us per launch)\n",
                static_cast<unsigned long long>(s.launches), s.kernel_seconds * 1e3, s.span_seconds * 1e3,
                between * 1e3, s.launches ? between * 1e6 / double(s.launches) : 0.0);
  out += line;
  return out;
}

}  // namespace gesturecl
