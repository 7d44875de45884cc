#include "data/synth/synth_motion.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace gesturecl::data {

namespace {

constexpr double kPi = 3.14159265358979323846;
using V3 = std::array<double, 3>;
using M3 = std::array<double, 9>;  // row-major

V3 operator+(V3 a, V3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 operator-(V3 a, V3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 operator*(double s, V3 a) { return {s * a[0], s * a[1], s * a[2]}; }
double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(V3 a, V3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(V3 a) { return std::sqrt(dot(a, a)); }
V3 unit(V3 a) { return (1.0 / std::max(norm(a), 1e-12)) * a; }

M3 identity() { return {1, 0, 0, 0, 1, 0, 0, 0, 1}; }
M3 mul(const M3& a, const M3& b) {
  M3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return c;
}
M3 transpose(const M3& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }
V3 rotate(const M3& m, V3 v) {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}
// Rotation by `angle` radians about the unit axis k (Rodrigues).
M3 rotation(V3 k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return {t * k[0] * k[0] + c,        t * k[0] * k[1] - s * k[2], t * k[0] * k[2] + s * k[1],
          t * k[0] * k[1] + s * k[2], t * k[1] * k[1] + c,        t * k[1] * k[2] - s * k[0],
          t * k[0] * k[2] - s * k[1], t * k[1] * k[2] + s * k[0], t * k[2] * k[2] + c};
}
M3 rot_x(double deg) { return rotation({1, 0, 0}, deg * kPi / 180); }
M3 rot_y(double deg) { return rotation({0, 1, 0}, deg * kPi / 180); }
M3 rot_z(double deg) { return rotation({0, 0, 1}, deg * kPi / 180); }
// The smallest rotation taking unit a to unit b.
M3 rot_between(V3 a, V3 b) {
  const V3 c = cross(a, b);
  const double s = norm(c), d = dot(a, b);
  if (s < 1e-9) {
    if (d > 0) return identity();
    V3 axis = std::abs(a[0]) < 0.9 ? cross(a, {1, 0, 0}) : cross(a, {0, 1, 0});
    return rotation(unit(axis), kPi);
  }
  return rotation((1.0 / s) * c, std::atan2(s, d));
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (double(rng() >> 11) * (1.0 / 9007199254740992.0));
}
double min_jerk(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10 - 15 * x + 6 * x * x);
}

const char* kFingers[5] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};

// Joint indices of the skeleton.
struct Layout {
  int hips, spine, spine1, spine2, neck, head;
  int clavicle[2], arm[2], forearm[2], hand[2];
  int finger[2][5][4];  // segments 1-3 and the tip
};

Layout build_skeleton(BvhMotion& m) {
  Layout L{};
  const auto add = [&](const std::string& name, int parent, V3 offset, bool pos = false, bool end = false) {
    m.joints.push_back({name, parent, offset, pos, end});
    return static_cast<int>(m.joints.size()) - 1;
  };
  L.hips = add("Hips", -1, {0, 0, 0}, true);
  L.spine = add("Spine", L.hips, {0, 8, 0});
  L.spine1 = add("Spine1", L.spine, {0, 12, 0});
  L.spine2 = add("Spine2", L.spine1, {0, 12, 0});
  L.neck = add("Neck", L.spine2, {0, 14, 0});
  L.head = add("Head", L.neck, {0, 9, 0});
  add("", L.head, {0, 16, 0}, false, true);
  // Finger bases on the hand, segment lengths (three segments; the tip is the third's end).
  const V3 base[5] = {{2.5, -1.5, 3.0}, {9.5, 0, 2.2}, {10.0, 0, 0.6}, {9.5, 0, -1.0}, {8.5, 0, -2.5}};
  const double seg[5][3] = {{3.5, 3.0, 2.5}, {4.0, 2.5, 2.0}, {4.5, 2.8, 2.2}, {4.2, 2.6, 2.0}, {3.2, 2.0, 1.8}};
  const V3 thumb_dir = unit({0.6, -0.2, 0.78});
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;  // left +x, right -x
    const std::string side = s == 0 ? "Left" : "Right";
    L.clavicle[s] = add(side + "Shoulder", L.spine2, {3 * x, 9, 0});
    L.arm[s] = add(side + "Arm", L.clavicle[s], {15 * x, 0, 0});
    L.forearm[s] = add(side + "ForeArm", L.arm[s], {28 * x, 0, 0});
    L.hand[s] = add(side + "Hand", L.forearm[s], {25 * x, 0, 0});
    for (int f = 0; f < 5; ++f) {
      const V3 dir = f == 0 ? V3{thumb_dir[0] * x, thumb_dir[1], thumb_dir[2]} : V3{x, 0, 0};
      int parent = L.hand[s];
      V3 offset{base[f][0] * x, base[f][1], base[f][2]};
      for (int k = 0; k < 4; ++k) {
        const std::string name = side + kFingers[f] + (k < 3 ? std::to_string(k + 1) : "Tip");
        parent = L.finger[s][f][k] = add(name, parent, offset);
        if (k < 3) offset = seg[f][k] * dir;
      }
      add("", parent, {0, 0, 0}, false, true);
    }
  }
  return L;
}

// A key pose: the wrist targets and the finger curl (degrees) of each hand, reached at t.
struct Key {
  double t = 0;
  V3 wrist[2];
  double curl[2] = {25, 25};
};

struct Planner {
  std::mt19937_64& rng;
  double take_end;  // the take's length (s): no phase reaches past it
  std::vector<Key> keys;
  std::vector<PhaseSegment> phases;
  V3 rest[2], rest_hold[2];
  enum State { Rest, RestHold, Holding } state = Rest;
  double t = 0;

  void label(double a, double b, Phase p) {
    if (b > a + 1e-6) phases.push_back({a, b, p, ""});
  }
  void key_at(double when, const V3 w[2], const double c[2]) {
    Key k;
    k.t = when;
    for (int s = 0; s < 2; ++s) {
      k.wrist[s] = w[s];
      k.curl[s] = c[s];
    }
    keys.push_back(k);
  }
  void stay(double when) {
    Key k = keys.back();
    k.t = when;
    keys.push_back(k);
  }
  void move(double when, const V3 w[2], double curl) {
    const double c[2] = {curl, curl};
    key_at(when, w, c);
  }
  // From t to `until`: hold, retract or rest, as the gap allows.
  void settle(double until, bool gesture_follows) {
    const double gap = until - t;
    if (gap <= 1e-6) return;
    if (state == Holding) {
      if (gesture_follows && gap <= 0.7) {
        stay(until);
        label(t, until, Phase::Hold);
        t = until;
        return;
      }
      const double h = std::min(uniform(rng, 0.1, 0.35), 0.25 * gap);
      stay(t + h);
      label(t, t + h, Phase::Hold);
      t += h;
      const bool full = gap > 1.6;
      const double r = std::min(full ? uniform(rng, 0.45, 0.75) : uniform(rng, 0.35, 0.55), until - t);
      move(t + r, full ? rest : rest_hold, 25);
      label(t, t + r, full ? Phase::Retract : Phase::PartialRetract);
      t += r;
      state = full ? Rest : RestHold;
    } else if (state == RestHold && gap > 2.5 && uniform(rng, 0, 1) < 0.5) {
      const double r = std::min(uniform(rng, 0.5, 0.8), gap);
      move(t + r, rest, 25);
      label(t, t + r, Phase::Retract);
      t += r;
      state = Rest;
    }
    stay(until);
    label(t, until, state == Rest ? Phase::None : Phase::RestHold);
    t = until;
  }
  // A gesture whose stroke is centred near `peak`, of a size that grows with `prominence`.
  void gesture(double peak, double prominence) {
    const double sd = uniform(rng, 0.12, 0.28);
    const double s0 = peak - 0.45 * sd, s1 = s0 + sd;
    const double pd = uniform(rng, 0.35, 0.65);
    const double pre = uniform(rng, 0, 1) < 0.12 ? uniform(rng, 0.1, 0.25) : 0.0;
    const double prep_start = s0 - pre - pd;
    if (prep_start < t + 0.05) return;  // too close to the previous gesture
    if (s1 > take_end) return;          // its stroke would end after the take
    settle(prep_start, true);
    const double r = uniform(rng, 0, 1);
    // Right alone below 0.45, left alone below 0.70, both above.
    const bool use[2] = {r >= 0.45, r < 0.45 || r >= 0.70};  // left, right
    const double amplitude = std::clamp((12.0 + 14.0 * prominence) * uniform(rng, 0.7, 1.3), 8.0, 35.0);
    const double shapes[4] = {5, 25, 60, 85};  // open, relaxed, pointing-like, fist
    const double curl = shapes[rng() % 4];
    // Stroke direction: a beat (down), outward, or forward, perturbed.
    const double d = uniform(rng, 0, 1);
    V3 dir = d < 0.5 ? V3{0, -1, 0.2} : d < 0.75 ? V3{1, -0.3, 0} : V3{0, 0.2, 1};
    dir = unit(dir + V3{uniform(rng, -0.3, 0.3), uniform(rng, -0.3, 0.3), uniform(rng, -0.3, 0.3)});
    const V3 centre{uniform(rng, 5, 26), uniform(rng, 112, 134), uniform(rng, 24, 38)};
    V3 start[2], end[2];
    const Key now = keys.back();
    for (int s = 0; s < 2; ++s) {
      const double x = s == 0 ? 1.0 : -1.0;
      if (use[s]) {
        start[s] = {centre[0] * x, centre[1], centre[2]};
        const V3 dv{dir[0] * x, dir[1], dir[2]};
        end[s] = start[s] + amplitude * dv;
      } else {
        // The other hand goes to (or stays at) a rest pose.
        start[s] = end[s] = (state == Rest && now.wrist[s] == rest[s]) ? rest[s] : rest_hold[s];
      }
    }
    move(prep_start + pd, start, curl);
    label(prep_start, prep_start + pd, Phase::Preparation);
    t = prep_start + pd;
    if (pre > 0) {
      stay(s0);
      label(t, s0, Phase::PreHold);
      t = s0;
    }
    if (uniform(rng, 0, 1) < 0.04) {  // an independent hold: a held pose without a stroke
      const double until = std::min(s1 + uniform(rng, 0.3, 0.8), take_end);
      stay(until);
      label(t, until, Phase::IndependentHold);
      t = until;
    } else {
      move(s1, end, curl);
      label(t, s1, Phase::Stroke);
      t = s1;
    }
    state = Holding;
  }
};

// Smooth idle noise: a sum of sines with drawn frequencies and phases.
struct Idle {
  double f[3], p[3], a[3];
  Idle(std::mt19937_64& rng, double amplitude) {
    for (int i = 0; i < 3; ++i) {
      f[i] = uniform(rng, 0.12, 0.55);
      p[i] = uniform(rng, 0, 2 * kPi);
      a[i] = amplitude * uniform(rng, 0.5, 1.0);
    }
  }
  double at(double t) const {
    double s = 0;
    for (int i = 0; i < 3; ++i) s += a[i] * std::sin(2 * kPi * f[i] * t + p[i]);
    return s;
  }
};

}  // namespace

BvhMotion synthetic_skeleton() {
  BvhMotion m;
  build_skeleton(m);
  return m;
}

std::vector<ProsodicPeak> prosodic_peaks(const Audio& a, const config::FeatureConfig& c, std::vector<bool>* active_out) {
  // F0 alone (the MFCCs are not needed here), on the feature frames (frame i centred on i * hop).
  const int F = a.samples.size() >= size_t(c.window) ? analysis_frames(long(a.samples.size()), c) : 0;
  std::vector<float> f0 = pitch(a.samples, c, F);
  clean_pitch(f0, c);
  std::vector<double> energy(static_cast<size_t>(F));
  for (int i = 0; i < F; ++i) {
    double e = 0;
    for (int n = 0; n < c.window; ++n) {
      const long k = long(i) * c.hop - c.window / 2 + n;
      const double v = k >= 0 && k < long(a.samples.size()) ? a.samples[size_t(k)] : 0.0;
      e += v * v;
    }
    energy[size_t(i)] = 10 * std::log10(e / c.window + 1e-12);
  }
  return prosodic_peaks(energy, f0, double(c.hop) / c.sample_rate, c.window / 2.0 / c.sample_rate, active_out);
}

std::vector<ProsodicPeak> prosodic_peaks(const std::vector<double>& energy, const std::vector<float>& f0,
                                         double frame_seconds, double time0, std::vector<bool>* active_out) {
  const int F = int(std::min(energy.size(), f0.size()));
  double top = -200;
  for (int i = 0; i < F; ++i) top = std::max(top, energy[size_t(i)]);
  std::vector<bool> active(static_cast<size_t>(F));
  double sum_e = 0, sq_e = 0, sum_f = 0, sq_f = 0;
  int n_e = 0, n_f = 0;
  for (int i = 0; i < F; ++i) {
    active[size_t(i)] = energy[size_t(i)] > top - 35;
    if (!active[size_t(i)]) continue;
    sum_e += energy[size_t(i)];
    sq_e += energy[size_t(i)] * energy[size_t(i)];
    ++n_e;
    if (f0[size_t(i)] > 0) {
      sum_f += f0[size_t(i)];
      sq_f += double(f0[size_t(i)]) * f0[size_t(i)];
      ++n_f;
    }
  }
  if (active_out) *active_out = active;
  std::vector<ProsodicPeak> peaks;
  if (n_e < 10) return peaks;
  const double me = sum_e / n_e, se = std::sqrt(std::max(sq_e / n_e - me * me, 1e-9));
  const double mf = n_f ? sum_f / n_f : 0, sf = n_f ? std::sqrt(std::max(sq_f / n_f - mf * mf, 1e-9)) : 1;
  std::vector<double> score(size_t(F), -10);
  for (int i = 0; i < F; ++i) {
    if (!active[size_t(i)]) continue;
    score[size_t(i)] = (energy[size_t(i)] - me) / se + (f0[size_t(i)] > 0 ? (f0[size_t(i)] - mf) / sf : 0.0);
  }
  // Smoothed over 50 ms, then local maxima over +-100 ms above 0.5, greedily 0.45 s apart.
  std::vector<double> smooth(size_t(F), -10);
  for (int i = 2; i + 2 < F; ++i) {
    double s = 0;
    for (int k = -2; k <= 2; ++k) s += score[size_t(i + k)];
    smooth[size_t(i)] = s / 5;
  }
  std::vector<std::pair<double, int>> cand;
  for (int i = 10; i + 10 < F; ++i) {
    if (!active[size_t(i)] || smooth[size_t(i)] < 0.5) continue;
    bool top_here = true;
    for (int k = -10; k <= 10 && top_here; ++k) top_here = smooth[size_t(i + k)] <= smooth[size_t(i)];
    if (top_here) cand.push_back({smooth[size_t(i)], i});
  }
  std::sort(cand.rbegin(), cand.rend());
  for (const auto& [s, i] : cand) {
    const double t = time0 + i * frame_seconds;
    bool far = true;
    for (const ProsodicPeak& p : peaks) far = far && std::abs(p.time - t) >= 0.45;
    if (far) peaks.push_back({t, s});
  }
  std::sort(peaks.begin(), peaks.end(), [](const auto& x, const auto& y) { return x.time < y.time; });
  return peaks;
}

SynthMotion synthesize_motion(const Audio& speech16k, double seconds, std::mt19937_64& rng, double fps) {
  SynthMotion out;
  BvhMotion& m = out.bvh;
  const Layout L = build_skeleton(m);
  m.fps = fps;
  m.frames = static_cast<int>(std::floor(seconds * fps));
  const size_t J = m.joints.size();

  // Plan the phases and key poses from the prosodic peaks.
  config::FeatureConfig fc;
  fc.sample_rate = speech16k.sample_rate;
  std::vector<bool> active;
  out.peaks = prosodic_peaks(speech16k, fc, &active);
  Planner plan{rng, seconds, {}, {}, {}, {}};
  for (int s = 0; s < 2; ++s) {
    const double x = s == 0 ? 1.0 : -1.0;
    plan.rest[s] = {20 * x, 90, 3};
    plan.rest_hold[s] = {9 * x, 101, 20};
  }
  plan.move(0.0, plan.rest, 25);
  for (const ProsodicPeak& p : out.peaks) {
    if (uniform(rng, 0, 1) < 0.25) continue;  // not every accent gets a gesture
    plan.gesture(p.time, std::min(p.prominence, 3.0) / 2.0);
  }
  plan.settle(seconds, false);
  out.phases = plan.phases;

  // Evaluate per frame.
  Idle idle_hand[2][3] = {{Idle(rng, 0.4), Idle(rng, 0.4), Idle(rng, 0.4)},
                          {Idle(rng, 0.4), Idle(rng, 0.4), Idle(rng, 0.4)}};
  const Idle sway(rng, 1.2), twist(rng, 1.5), head_idle(rng, 2.0), head_turn(rng, 3.0);
  const double breath_period = uniform(rng, 3.5, 5.0), breath_phase = uniform(rng, 0, 2 * kPi);
  std::vector<double> stroke_centres;
  for (const PhaseSegment& p : out.phases)
    if (p.phase == Phase::Stroke) stroke_centres.push_back(0.5 * (p.start + p.end));

  m.translations.assign(size_t(m.frames) * J * 3, 0.0);
  m.rotations.assign(size_t(m.frames) * J * 9, 0.0);
  std::vector<M3> local(J, identity()), world_r(J);
  std::vector<V3> world_p(J);
  size_t k = 0;
  for (int f = 0; f < m.frames; ++f) {
    const double t = f / fps;
    while (k + 1 < plan.keys.size() && plan.keys[k + 1].t <= t) ++k;
    const Key& a = plan.keys[k];
    const Key& b = k + 1 < plan.keys.size() ? plan.keys[k + 1] : a;
    const double w = b.t > a.t ? min_jerk((t - a.t) / (b.t - a.t)) : 1.0;
    std::fill(local.begin(), local.end(), identity());
    // Spine: breathing, sway; head: nods with the strokes, idle turns.
    double nod = 0;
    for (double c : stroke_centres) nod += std::exp(-0.5 * (t - c) * (t - c) / (0.12 * 0.12));
    local[size_t(L.spine)] = mul(rot_y(twist.at(t)), rot_z(sway.at(t)));
    local[size_t(L.spine1)] = rot_x(1.2 * std::sin(2 * kPi * t / breath_period + breath_phase));
    local[size_t(L.head)] = mul(rot_x(5.0 * nod + head_idle.at(t)), rot_y(head_turn.at(t)));
    V3 wrist[2];
    double curl[2];
    for (int s = 0; s < 2; ++s) {
      wrist[s] = a.wrist[s] + w * (b.wrist[s] - a.wrist[s]);
      wrist[s] = wrist[s] + V3{idle_hand[s][0].at(t), idle_hand[s][1].at(t), idle_hand[s][2].at(t)};
      curl[s] = a.curl[s] + w * (b.curl[s] - a.curl[s]);
      // The clavicle lifts with the hand.
      const double lift = std::clamp((wrist[s][1] - 118.0) / 25.0, 0.0, 1.0);
      local[size_t(L.clavicle[s])] = rot_z((s == 0 ? 1 : -1) * 6.0 * lift);
    }
    // Forward kinematics down to the shoulders.
    const auto fk = [&](int j) {
      const int p = m.joints[size_t(j)].parent;
      const V3 off = m.joints[size_t(j)].offset;
      if (p < 0) {
        world_r[size_t(j)] = local[size_t(j)];
        world_p[size_t(j)] = {0, 100, 0};
      } else {
        world_r[size_t(j)] = mul(world_r[size_t(p)], local[size_t(j)]);
        world_p[size_t(j)] = world_p[size_t(p)] + rotate(world_r[size_t(p)], off);
      }
    };
    for (int j : {L.hips, L.spine, L.spine1, L.spine2, L.neck, L.head}) fk(j);
    for (int s = 0; s < 2; ++s) {
      const double x = s == 0 ? 1.0 : -1.0;
      fk(L.clavicle[s]);
      fk(L.arm[s]);
      // Two-bone IK: shoulder S, target W, elbow towards the pole (down, back, a little out).
      const V3 S = world_p[size_t(L.arm[s])];
      const double l1 = 28, l2 = 25;
      V3 toW = wrist[s] - S;
      double d = norm(toW);
      const double reach = l1 + l2 - 0.05;
      if (d > reach) {
        toW = (reach / d) * toW;
        d = reach;
      }
      d = std::max(d, std::abs(l1 - l2) + 0.05);
      const V3 u = unit(toW);
      const V3 pole{0.3 * x, -1, -0.4};
      const V3 v = unit(pole - dot(pole, u) * u);
      const double along = (l1 * l1 - l2 * l2 + d * d) / (2 * d);
      const double up = std::sqrt(std::max(l1 * l1 - along * along, 0.0));
      const V3 E = S + along * u + up * v;
      const V3 W = S + d * u;
      const V3 rest_dir{x, 0, 0};
      const M3& parent = world_r[size_t(L.clavicle[s])];
      local[size_t(L.arm[s])] = rot_between(rest_dir, unit(rotate(transpose(parent), E - S)));
      const M3 arm_world = mul(parent, local[size_t(L.arm[s])]);
      local[size_t(L.forearm[s])] = rot_between(rest_dir, unit(rotate(transpose(arm_world), W - E)));
      // Hand: a slight flex; fingers curl towards the palm (-y in the rest pose).
      local[size_t(L.hand[s])] = rot_z(-x * 0.15 * curl[s]);
      for (int fi = 0; fi < 5; ++fi) {
        for (int seg = 0; seg < 3; ++seg) {
          const double c = curl[s] * (fi == 0 ? 0.5 : 1.0) * (seg == 0 ? 0.8 : 1.0);
          local[size_t(L.finger[s][fi][seg])] = fi == 0 ? rot_y(x * c * 0.6) : rot_z(-x * c);
        }
      }
    }
    for (size_t j = 0; j < J; ++j) {
      std::copy(local[j].begin(), local[j].end(), m.rotations.begin() + long((size_t(f) * J + j) * 9));
    }
    m.translations[(size_t(f) * J + size_t(L.hips)) * 3 + 1] = 100.0;
  }
  return out;
}

}  // namespace gesturecl::data
