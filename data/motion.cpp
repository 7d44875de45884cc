#include "data/motion.hpp"
#include "io/text.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <pthread.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace gesturecl::data {

int Skeleton::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

namespace {

// The key of a channel at frame f: keys are per tick (BVH: one per frame); a channel with fewer
// keys than frames holds its last key.
template <typename Key>
const Key& key_at(const Key* keys, unsigned count, int f) {
  return keys[std::min<unsigned>(unsigned(f), count - 1)];
}

// A number token of a BVH file: the whole token is a finite decimal number.
bool finite_number(const std::string& token, double& value) {
  if (token.empty()) return false;
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && std::isfinite(value);
}

// Runs f on a thread with a stack of `bytes` and rethrows what it throws: assimp's importers
// and scene conversion recurse over the node hierarchy.
void on_large_stack(size_t bytes, const std::function<void()>& f) {
  struct Job {
    const std::function<void()>* f;
    std::exception_ptr error;
  } job{&f, nullptr};
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, bytes);
  pthread_t thread;
  auto run = [](void* p) -> void* {
    auto* j = static_cast<Job*>(p);
    try {
      (*j->f)();
    } catch (...) {
      j->error = std::current_exception();
    }
    return nullptr;
  };
  const int rc = pthread_create(&thread, &attr, run, &job);
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    f();  // no thread to be had: run here
    return;
  }
  pthread_join(thread, nullptr);
  if (job.error) std::rethrow_exception(job.error);
}

}  // namespace

void check_bvh(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path + ": cannot open for reading");
  std::string line;
  int line_no = 0, depth = 0, max_depth = 0, joints = 0;
  long channels = 0;
  auto where = [&] { return path + ":" + std::to_string(line_no) + ": "; };
  // The hierarchy: braces nest at most kMaxBvhDepth deep, every CHANNELS count is small, every
  // OFFSET is three finite numbers.
  bool motion = false;
  std::vector<std::string> tokens;
  auto split = [&](std::string l) {  // braces are tokens of their own, even in "}}"
    for (size_t at = 0; (at = l.find_first_of("{}", at)) != std::string::npos; at += 3) l.insert(at + 1, " ").insert(at, " ");
    tokens.clear();
    std::istringstream ts(l);
    for (std::string t; ts >> t;) tokens.push_back(t);
  };
  while (!motion && std::getline(in, line)) {
    ++line_no;
    split(line);
    for (size_t i = 0; i < tokens.size(); ++i) {
      const std::string& t = tokens[i];
      if (t == "{") {
        if (++depth > kMaxBvhDepth) {
          throw DataError(where() + "the joint hierarchy nests deeper than " + std::to_string(kMaxBvhDepth) +
                          " levels (no real skeleton does)");
        }
        max_depth = std::max(max_depth, depth);
      } else if (t == "}") {
        if (--depth < 0) throw DataError(where() + "a '}' closes no joint");
      } else if (t == "ROOT" || t == "JOINT") {
        ++joints;
      } else if (t == "OFFSET") {
        double v;
        if (i + 3 >= tokens.size()) {
          throw DataError(where() + "OFFSET needs three numbers");
        }
        for (size_t k = 1; k <= 3; ++k) {
          if (!finite_number(tokens[i + k], v)) {
            throw DataError(where() + "OFFSET value '" + tokens[i + k] + "' is not a finite number");
          }
        }
        i += 3;
      } else if (t == "CHANNELS") {
        double n;
        if (i + 1 >= tokens.size() || !finite_number(tokens[i + 1], n) || n != std::floor(n) || n < 0 || n > 6) {
          throw DataError(where() + "CHANNELS needs a count from 0 to 6");
        }
        if (i + 1 + size_t(n) >= tokens.size()) {
          throw DataError(where() + "CHANNELS " + std::to_string(int(n)) + " names fewer channels");
        }
        channels += long(n);
        i += 1 + size_t(n);
      } else if (t == "MOTION") {
        motion = true;
        break;
      }
    }
  }
  if (!motion) throw DataError(path + ": no MOTION section (not a BVH file, or cut short)");
  if (depth != 0) throw DataError(path + ": the hierarchy's braces do not balance before MOTION");
  if (joints == 0) throw DataError(path + ": the hierarchy has no joint");
  // The motion: "Frames: N", "Frame Time: T", then N or more lines of `channels` finite numbers.
  long frames = -1;
  double frame_time = 0;
  while (std::getline(in, line)) {
    ++line_no;
    split(line);
    if (tokens.empty()) continue;
    if (frames < 0) {
      double n;
      if (tokens.size() != 2 || tokens[0] != "Frames:" || !finite_number(tokens[1], n) || n < 0 || n != std::floor(n)) {
        throw DataError(where() + "expected 'Frames: N' with N a whole number");
      }
      frames = long(n);
      continue;
    }
    if (frame_time <= 0) {
      if (tokens.size() != 3 || tokens[0] != "Frame" || tokens[1] != "Time:" || !finite_number(tokens[2], frame_time) ||
          frame_time <= 0) {
        throw DataError(where() + "expected 'Frame Time: T' with T a positive number of seconds");
      }
      break;
    }
  }
  if (frame_time <= 0) throw DataError(path + ": the MOTION section has no 'Frames:' and 'Frame Time:' lines");
  long frame_lines = 0;
  while (std::getline(in, line)) {
    ++line_no;
    split(line);
    if (tokens.empty()) continue;
    ++frame_lines;
    if (long(tokens.size()) != channels) {
      throw DataError(where() + "frame " + std::to_string(frame_lines - 1) + " has " + std::to_string(tokens.size()) +
                      " values; the hierarchy declares " + std::to_string(channels) + " channels");
    }
    for (const std::string& t : tokens) {
      double v;
      if (!finite_number(t, v)) {
        throw DataError(where() + "frame " + std::to_string(frame_lines - 1) + ": '" + t + "' is not a finite number");
      }
    }
  }
  // More lines than declared (a common exporter's off-by-one, e.g. assimp's Boxing_Toes.bvh):
  // the declared frames are read, as every BVH reader does. Fewer: the file was cut short.
  if (frame_lines < frames) {
    throw DataError(path + ": holds " + std::to_string(frame_lines) + " frame lines; its header declares Frames: " +
                    std::to_string(frames) + " (cut short?)");
  }
}

MotionClip import_motion(const std::string& path, const ImportOptions& options) {
  if (!std::filesystem::exists(path)) throw DataError(path + ": no such motion file");
  if (!std::filesystem::is_regular_file(path)) throw DataError(path + ": not a regular file");
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  // assimp's BVH reader takes values token by token (a frame line with a missing value borrows
  // the next line's) and recurses per joint: our own check of the text comes first.
  if (ext == ".bvh") check_bvh(path);
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
  on_large_stack(size_t(256) << 20, [&] { scene = importer.ReadFile(path, 0); });
  if (scene == nullptr) throw DataError(path + ": cannot import: " + importer.GetErrorString());
  if (scene->mNumAnimations == 0) throw DataError(path + ": has no animation");
  const aiAnimation* anim = scene->mAnimations[0];
  if (anim->mNumChannels == 0) throw DataError(path + ": its animation has no channels");

  MotionClip clip;
  std::vector<const aiNode*> nodes;
  // The hierarchy in depth-first order, walked with an explicit stack (no recursion), refused
  // past kMaxBvhDepth levels (an FBX file reaches here unchecked).
  struct Pending {
    const aiNode* node;
    int parent, depth;
  };
  std::vector<Pending> stack{{scene->mRootNode, -1, 0}};
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    if (p.depth > kMaxBvhDepth) {
      throw DataError(path + ": the joint hierarchy nests deeper than " + std::to_string(kMaxBvhDepth) +
                      " levels (no real skeleton does)");
    }
    const int me = static_cast<int>(nodes.size());
    nodes.push_back(p.node);
    clip.skeleton.names.push_back(p.node->mName.C_Str());
    clip.skeleton.parents.push_back(p.parent);
    for (unsigned i = p.node->mNumChildren; i-- > 0;) stack.push_back({p.node->mChildren[i], me, p.depth + 1});
  }

  std::map<std::string, const aiNodeAnim*> channels;
  unsigned frames = 0;
  for (unsigned c = 0; c < anim->mNumChannels; ++c) {
    const aiNodeAnim* ch = anim->mChannels[c];
    channels[ch->mNodeName.C_Str()] = ch;
    frames = std::max({frames, ch->mNumPositionKeys, ch->mNumRotationKeys, ch->mNumScalingKeys});
  }
  int root = -1;
  if (!options.root.empty()) {
    root = clip.skeleton.find(options.root);
    if (root < 0) throw DataError(path + ": has no root joint '" + options.root + "'");
  } else {
    for (size_t i = 0; i < nodes.size() && root < 0; ++i) {
      auto it = channels.find(clip.skeleton.names[i]);
      if (it != channels.end() && it->second->mNumPositionKeys > 1) root = static_cast<int>(i);
    }
    if (root < 0) root = 0;
  }
  const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
  // A BVH Frame Time of 0 (or absurd) gives no usable frame rate; resampling would divide by it.
  if (!std::isfinite(tps) || tps < 1.0 || tps > 10000.0) {
    throw DataError(path + ": a frame rate of " + io::number(tps) + " fps (BVH: 1 / Frame Time) is outside [1, 10000]");
  }
  clip.fps = tps;
  clip.frames = static_cast<int>(frames);
  const int J = clip.joints();
  clip.positions.resize(size_t(frames) * J * 3);
  std::vector<aiMatrix4x4> world(static_cast<size_t>(J));
  for (int f = 0; f < clip.frames; ++f) {
    for (int j = 0; j < J; ++j) {
      const aiNode* n = nodes[size_t(j)];
      aiMatrix4x4 local = n->mTransformation;
      auto it = channels.find(clip.skeleton.names[size_t(j)]);
      if (it != channels.end()) {
        const aiNodeAnim* ch = it->second;
        aiVector3D t(local.a4, local.b4, local.c4), s(1, 1, 1);
        aiQuaternion r;
        if (ch->mNumPositionKeys) t = key_at(ch->mPositionKeys, ch->mNumPositionKeys, f).mValue;
        if (ch->mNumRotationKeys) r = key_at(ch->mRotationKeys, ch->mNumRotationKeys, f).mValue;
        if (ch->mNumScalingKeys) s = key_at(ch->mScalingKeys, ch->mNumScalingKeys, f).mValue;
        local = aiMatrix4x4(s, r, t);
      }
      if (options.lock_root && j == root) local = aiMatrix4x4();
      const int p = clip.skeleton.parents[size_t(j)];
      world[size_t(j)] = p < 0 ? local : world[size_t(p)] * local;
      float* out = &clip.positions[(size_t(f) * J + j) * 3];
      out[0] = world[size_t(j)].a4;
      out[1] = world[size_t(j)].b4;
      out[2] = world[size_t(j)].c4;
      if (!std::isfinite(out[0]) || !std::isfinite(out[1]) || !std::isfinite(out[2])) {
        throw DataError(path + ": frame " + std::to_string(f) + ": joint '" + clip.skeleton.names[size_t(j)] +
                        "' is not at a finite position (a nan, inf or overflowing channel value)");
      }
    }
  }
  return clip;
}

MotionClip resample_motion(const MotionClip& clip, double fps) {
  if (clip.frames == 0 || std::abs(fps - clip.fps) < 1e-9) return clip;
  MotionClip out;
  out.skeleton = clip.skeleton;
  out.fps = fps;
  const double duration = (clip.frames - 1) / clip.fps;
  out.frames = static_cast<int>(std::floor(duration * fps + 1e-9)) + 1;
  const size_t stride = size_t(clip.joints()) * 3;
  out.positions.resize(size_t(out.frames) * stride);
  for (int i = 0; i < out.frames; ++i) {
    const double src = i * clip.fps / fps;
    const int a = std::min(static_cast<int>(std::floor(src)), clip.frames - 1);
    const int b = std::min(a + 1, clip.frames - 1);
    const double w = src - a;
    for (size_t k = 0; k < stride; ++k) {
      out.positions[size_t(i) * stride + k] = static_cast<float>(
          (1 - w) * clip.positions[size_t(a) * stride + k] + w * clip.positions[size_t(b) * stride + k]);
    }
  }
  return out;
}

void hold_leading_frames(MotionClip& clip, int n, const std::string& path) {
  if (n <= 0) return;
  if (clip.frames <= n) {
    throw DataError(path + ": " + std::to_string(clip.frames) + " frames, but the joint map replaces the first " +
                    std::to_string(n) + " by the pose after them");
  }
  const size_t stride = size_t(clip.joints()) * 3;
  for (int f = 0; f < n; ++f)
    std::copy(clip.positions.begin() + long(size_t(n) * stride), clip.positions.begin() + long(size_t(n + 1) * stride),
              clip.positions.begin() + long(size_t(f) * stride));
}

MotionClip subsample_motion(const MotionClip& clip, int step, int offset) {
  if (step <= 0 || offset < 0 || offset >= step) throw DataError("subsample: need 0 <= offset < step");
  MotionClip out;
  out.skeleton = clip.skeleton;
  out.fps = clip.fps / step;
  const size_t stride = size_t(clip.joints()) * 3;
  for (int f = offset; f < clip.frames; f += step) {
    out.positions.insert(out.positions.end(), clip.positions.begin() + long(size_t(f) * stride),
                         clip.positions.begin() + long(size_t(f + 1) * stride));
    ++out.frames;
  }
  return out;
}

}  // namespace gesturecl::data
