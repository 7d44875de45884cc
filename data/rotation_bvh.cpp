#include "data/rotation_bvh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace gesturecl::data {

namespace {

using Vec = std::array<double, 3>;
using Mat = std::array<double, 9>;  // row-major

Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec& a) { return std::sqrt(dot(a, a)); }
Vec scaled(const Vec& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }

Mat identity() { return {1, 0, 0, 0, 1, 0, 0, 0, 1}; }
Mat mul(const Mat& a, const Mat& b) {
  Mat c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[size_t(i * 3 + j)] += a[size_t(i * 3 + k)] * b[size_t(k * 3 + j)];
  return c;
}
Mat transposed(const Mat& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }

// Rodrigues: the rotation by `angle` about the unit `axis`.
Mat axis_angle(const Vec& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  return {t * x * x + c, t * x * y - s * z, t * x * z + s * y,
          t * x * y + s * z, t * y * y + c, t * y * z - s * x,
          t * x * z - s * y, t * y * z + s * x, t * z * z + c};
}

// The smallest rotation taking unit a to unit b (a half turn about an axis perpendicular to a
// when they are opposite).
Mat swing(const Vec& a, const Vec& b) {
  const Vec axis = cross(a, b);
  const double s = norm(axis), c = std::clamp(dot(a, b), -1.0, 1.0);
  if (s < 1e-12) {
    if (c > 0) return identity();
    const Vec other = std::abs(a[0]) < 0.9 ? Vec{1, 0, 0} : Vec{0, 1, 0};
    const Vec p = cross(a, other);
    return axis_angle(scaled(p, 1.0 / norm(p)), M_PI);
  }
  return axis_angle(scaled(axis, 1.0 / s), std::atan2(s, c));
}

}  // namespace

BvhMotion positions_as_rotation_bvh(const std::vector<std::string>& names, const std::vector<int>& parents,
                                    const std::vector<float>& positions, int frames, double fps,
                                    const std::vector<double>& given) {
  const size_t P = names.size();
  if (parents.size() != P) throw DataError("positions_as_rotation_bvh: a parent per joint is needed");
  if (positions.size() != size_t(frames) * P * 3) throw DataError("positions_as_rotation_bvh: positions do not match frames x joints");
  if (frames < 1) throw DataError("positions_as_rotation_bvh: no frame");
  if (!given.empty() && given.size() != P) throw DataError("positions_as_rotation_bvh: a rest length per joint is needed");
  for (double l : given)
    if (!(l >= 0 && l < 1e4)) throw DataError("positions_as_rotation_bvh: a rest length of " + std::to_string(l) + " cm");
  for (size_t j = 0; j < P; ++j) {
    // Parents before children, so that one pass down the list places every joint.
    if (parents[j] < -1 || parents[j] >= int(j)) throw DataError("positions_as_rotation_bvh: joint " + names[j] + "'s parent must come before it");
  }
  const auto pos = [&](int f, int j) -> Vec {
    if (j < 0) return {0, 0, 0};
    const float* p = &positions[(size_t(f) * P + size_t(j)) * 3];
    return {p[0], p[1], p[2]};
  };
  // Rest bones: the mean direction, the median length.
  std::vector<Vec> rest(P), rest_dir(P);
  for (size_t j = 0; j < P; ++j) {
    Vec sum{0, 0, 0};
    std::vector<double> lengths(static_cast<size_t>(frames));
    for (int f = 0; f < frames; ++f) {
      const Vec d = sub(pos(f, int(j)), pos(f, parents[j]));
      const double n = norm(d);
      lengths[size_t(f)] = n;
      if (n > 1e-9) sum = {sum[0] + d[0] / n, sum[1] + d[1] / n, sum[2] + d[2] / n};
    }
    std::nth_element(lengths.begin(), lengths.begin() + long(frames / 2), lengths.end());
    const double length = given.empty() ? lengths[size_t(frames / 2)] : given[j], n = norm(sum);
    rest_dir[j] = n > 1e-9 ? scaled(sum, 1.0 / n) : Vec{0, 1, 0};
    rest[j] = scaled(rest_dir[j], length);
  }
  std::vector<std::vector<int>> children(P + 1);  // [P]: the root's
  for (size_t j = 0; j < P; ++j) children[parents[j] < 0 ? P : size_t(parents[j])].push_back(int(j));

  // The hierarchy. aim[k]: the model joint whose bone BVH joint k aims (-1: none, it keeps its
  // parent's rotation); from[k]: the model joint at which it sits (-1: the root).
  BvhMotion m;
  m.fps = fps;
  m.frames = frames;
  std::vector<int> aim, from;
  const auto add = [&](const std::string& name, int parent, const Vec& offset, bool end, int aims, int at) {
    m.joints.push_back({name, parent, offset, parent < 0, end});
    aim.push_back(aims);
    from.push_back(at);
    return int(m.joints.size()) - 1;
  };
  // node: a model joint (or -1, the root) already added as BVH joint k.
  std::function<void(int, int)> grow = [&](int node, int k) {
    const std::vector<int>& kids = children[node < 0 ? P : size_t(node)];
    if (kids.empty()) {
      const Vec d = rest_dir[size_t(node)];
      add("", k, scaled(d, 2.0), true, -1, node);
      return;
    }
    if (kids.size() == 1) {
      aim[size_t(k)] = kids[0];
      grow(kids[0], add(names[size_t(kids[0])], k, rest[size_t(kids[0])], false, -1, kids[0]));
      return;
    }
    const std::string base = node < 0 ? "Hips" : names[size_t(node)];
    for (int c : kids) {
      const int link = add(base + "_to_" + names[size_t(c)], k, {0, 0, 0}, false, c, node);
      grow(c, add(names[size_t(c)], link, rest[size_t(c)], false, -1, c));
    }
  };
  grow(-1, add("Hips", -1, {0, 0, 0}, false, -1, -1));

  const size_t J = m.joints.size();
  m.translations.assign(size_t(frames) * J * 3, 0.0);
  m.rotations.assign(size_t(frames) * J * 9, 0.0);
  std::vector<Mat> world(J);
  for (int f = 0; f < frames; ++f) {
    for (size_t k = 0; k < J; ++k) {
      const Mat parent_world = m.joints[k].parent < 0 ? identity() : world[size_t(m.joints[k].parent)];
      Mat w = parent_world;
      if (aim[k] >= 0) {
        const Vec d = sub(pos(f, aim[k]), pos(f, from[k]));
        const double n = norm(d);
        if (n > 1e-9 && norm(rest[size_t(aim[k])]) > 1e-9) w = swing(rest_dir[size_t(aim[k])], scaled(d, 1.0 / n));
      }
      world[k] = w;
      const Mat local = mul(transposed(parent_world), w);
      std::copy(local.begin(), local.end(), m.rotations.begin() + long((size_t(f) * J + k) * 9));
    }
  }
  return m;
}

}  // namespace gesturecl::data
