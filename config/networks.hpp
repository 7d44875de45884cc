// The sizes and dropout rates of the paper's six networks (§4.2, §5.1, §6; Figures 4-6). The
// defaults here are the paper's, or, where the paper is silent, ours (marked "not in the paper");
// configs/paper.toml states the same values and config/config reads it (a test keeps the two
// equal). Dropout rates are drop probabilities. Recurrent layers take Keras' two rates: `dropout`
// on the input x_t and `recurrent_dropout` on h_{t-1} (nn/layers/recurrent.hpp).
#pragma once

namespace gesturecl::config {

struct GeneratorConfig {
  int speech_features = 27;  // 26 MFCC + F0
  int dense = 256;           // Dense(256, relu)
  int gru = 256;
  int joints = 21;           // outputs: x, y, z of each joint
  // The dense layer's dropout and the GRU's input dropout differ between MSE pretraining and
  // adversarial training (§5.1).
  float dropout_pretrain = 0.3f;
  float dropout_adversarial = 0.2f;
  float gru_dropout_pretrain = 0.5f;
  float gru_dropout_adversarial = 0.2f;
  float gru_recurrent_dropout = 0.0f;  // not in the paper
};

struct PhaseClassifierConfig {
  int inputs = 49;     // x, y, z offsets of the 16 arm and hand joints (+ F0 when pitch)
  bool pitch = true;   // F0 as the last input (Table 2); false: the 48 offsets alone (Table 3)
  // Figure 4, which gives the layer sizes and rates, is lost from the text: not in the paper.
  int dense = 128;     // Dense(128, linear); not in the paper
  int lstm = 128;      // not in the paper
  int bilstm = 128;    // per direction; not in the paper
  int classes = 4;     // 4 or 6 (§4.1)
  float dropout = 0.2f;  // after each layer (§4.2); the rate: not in the paper
};

struct PhaseDiscriminatorConfig {
  // inputs = the classifier's classes + F0
  int dense = 256;
  int bilstm = 256;    // per direction
  float dropout = 0.5f;
  float rnn_dropout = 0.4f;
  float rnn_recurrent_dropout = 0.3f;
};

// The motion-realism and the displacement discriminators share this architecture.
struct MotionDiscriminatorConfig {
  int inputs = 90;     // motion realism: 63 joint values + 27 speech features; displacement: 48
  int dense = 256;
  int lstm = 256;
  float dropout = 0.5f;
  float rnn_dropout = 0.4f;
  float rnn_recurrent_dropout = 0.1f;
};

struct MinibatchDiscriminatorConfig {
  int features = 63;   // per frame; the input is all T frames flattened
  int kernels = 300;   // eq. 2: K kernels of C dimensions
  int dims = 5;        // not in the paper (Salimans et al. use 5 in their code)
  int dense = 256;     // the input transformation, relu; not in the paper (Figure 6 a's size)
  float dropout = 0.5f;  // not in the paper (Figure 6 b is lost; Figure 6 a's rate)
  int hidden = 256;    // the second feed-forward layer, relu; not in the paper
  // Whether the input transformation sees the flattened frames beside eq. 2's similarities
  // (Salimans et al.'s concat(x, f)); false: the similarities alone. Not in the paper.
  bool raw_input = false;
  // What eq. 2 compares: Window ("window"), each sequence's T frames flattened to one sample (the
  // sequences of the batch compared); Frames ("frames"), each frame's 63 joint values a sample (every
  // frame compared with the other sequences' frames of the same time step), the transformations applied per frame and
  // their output averaged over the frames before the sigmoid output. Not in the paper (its
  // Figure 6 b is lost; §6.3 says the discriminator receives the 63 joint values).
  enum class Input { Window, Frames };
  Input input = Input::Frames;
};

// The values of one sample eq. 2 compares: a frame's, or a window's frames flattened.
inline int minibatch_sample_values(const MinibatchDiscriminatorConfig& c, int frames) {
  return c.input == MinibatchDiscriminatorConfig::Input::Frames ? c.features : c.features * frames;
}

struct NetworksConfig {
  int frames = 100;  // T: 5 s at 20 fps
  GeneratorConfig generator;
  PhaseClassifierConfig phase_classifier;
  PhaseDiscriminatorConfig phase_discriminator;
  MotionDiscriminatorConfig motion_discriminator;
  MotionDiscriminatorConfig displacement_discriminator{48};
  MinibatchDiscriminatorConfig minibatch_discriminator;
};

}  // namespace gesturecl::config
