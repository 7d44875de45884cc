#include "data/motion.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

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

}  // namespace

MotionClip import_motion(const std::string& path, const ImportOptions& options) {
  if (!std::filesystem::exists(path)) throw DataError(path + ": no such motion file");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr) throw DataError(path + ": cannot import: " + importer.GetErrorString());
  if (scene->mNumAnimations == 0) throw DataError(path + ": has no animation");
  const aiAnimation* anim = scene->mAnimations[0];
  if (anim->mNumChannels == 0) throw DataError(path + ": its animation has no channels");

  MotionClip clip;
  std::vector<const aiNode*> nodes;
  std::function<void(const aiNode*, int)> walk = [&](const aiNode* n, int parent) {
    const int me = static_cast<int>(nodes.size());
    nodes.push_back(n);
    clip.skeleton.names.push_back(n->mName.C_Str());
    clip.skeleton.parents.push_back(parent);
    for (unsigned i = 0; i < n->mNumChildren; ++i) walk(n->mChildren[i], me);
  };
  walk(scene->mRootNode, -1);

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
    throw DataError(path + ": a frame rate of " + std::to_string(tps) + " fps (BVH: 1 / Frame Time) is outside [1, 10000]");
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
