"""PyTorch definitions of gesturecl's six networks, loading a gesturecl checkpoint.

The modules mirror nn/layers/*.hpp and nn/networks/*.hpp layer by layer under the same names,
so a checkpoint's tensors ("generator.gru.weight_ih_l0", "phase_classifier.bn.running_mean",
...) load with load_state_dict. Sizes are read from the tensors' shapes. Inference mode only: the recurrent
layers' Keras-style dropout (one mask per sequence, on x_t and h_{t-1}) has no PyTorch
counterpart, and in inference every dropout is off anyway. Batch norm uses eps 1e-3 (Keras).

Sequences are time-major, (T, B, F), as in gesturecl. Discriminators return logits (B,).

usage (Debian's PyTorch: run with /usr/bin/python3):
  gesturecl_torch.py summary CHECKPOINT
      the networks and their parameter counts, as PyTorch sees them
  gesturecl_torch.py compare CHECKPOINT INPUTS OUTPUTS [--abs A] [--rel R]
      runs every network of CHECKPOINT on INPUTS["<network>.x"] and compares with
      OUTPUTS["<network>.out"] (gesturecl's outputs on the same input, in inference mode;
      the phase classifier's output is its class probabilities); exits 1 on a mismatch
      |ours - torch| > A + R |torch|. When INPUTS also holds "motion" (T, B, 63), "speech"
      (T, B, 27) and "arm_columns", the classifier's input is built here from them as
      gesturecl builds it (frame offsets of the arm columns, then F0 when the checkpoint's
      config says [phase_classifier] pitch = true, the default) and its probabilities are
      compared with OUTPUTS["phase_classifier.from_motion"]
  gesturecl_torch.py steps CHECKPOINT BATCH OURS [--abs A] [--rel R]
      one training step of every kind of train/steps.hpp from CHECKPOINT on BATCH (speech,
      motion, labels, motion_std, arm_columns, finger_pairs, eq. 3's weights; metadata lr and
      the objective's weights), each under plain SGD, every dropout off; compares the gradient
      at every update and every loss with OURS ("<step>.<update>.<network>.<param>",
      "<step>.values" by train/steps.hpp's Slot); exits 1 on a mismatch
  gesturecl_torch.py time CHECKPOINT [--batch B] [--threads N] [--repeats R]
      the PyTorch twin of the benchmarked training steps (bench/training_step_bench.cpp) in
      float32 on N CPU threads (default 2) at the checkpoint's sizes: a classifier step and an
      MSE step (Adam), and a pair of adversarial steps (RMSprop: generate, each discriminator
      on real then generated windows with an update after each, the generator on eq. 3 with
      the discriminators' weights frozen, an objective step on the second of the pair), on a
      batch drawn from a unit normal; prints the median milliseconds of R timed repeats after
      one warm-up. The recurrent layers' Keras-style dropout has no PyTorch counterpart, so
      the twin's RNNs run without it (slightly less work than ours)
In Python: `networks = load_networks(path)` gives {name: module}, in float64 and eval mode.
"""
import argparse
import os
import sys
import tomllib

import torch
from torch import nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402

BN_EPS = 1e-3


def _bn(features):
    return nn.BatchNorm1d(features, eps=BN_EPS, momentum=0.01)


def _per_frame(layer, x):
    """A (rows, F) layer applied to every frame of x (T, B, F)."""
    T, B, F = x.shape
    return layer(x.reshape(T * B, F)).reshape(T, B, -1)


class Generator(nn.Module):
    """27 speech features -> Dense(relu) -> dropout -> BatchNorm -> GRU -> Dense: 63 joint values."""

    def __init__(self, sd):
        super().__init__()
        dense, inputs = sd["fc_in.weight"].shape
        hidden = sd["gru.weight_hh_l0"].shape[1]
        self.fc_in = nn.Linear(inputs, dense)
        self.bn = _bn(dense)
        self.gru = nn.GRU(dense, hidden)
        self.fc_out = nn.Linear(hidden, sd["fc_out.weight"].shape[0])

    def forward(self, x):
        a = torch.relu(self.fc_in(x))
        a = _per_frame(self.bn, a)
        h, _ = self.gru(a)
        return self.fc_out(h)


class PhaseClassifier(nn.Module):
    """49 inputs -> Dense -> LSTM -> BiLSTM -> BatchNorm -> Dense -> softmax per frame."""

    def __init__(self, sd):
        super().__init__()
        dense, inputs = sd["fc_in.weight"].shape
        h1 = sd["lstm.weight_hh_l0"].shape[1]
        h2 = sd["bilstm.weight_hh_l0"].shape[1]
        self.fc_in = nn.Linear(inputs, dense)
        self.lstm = nn.LSTM(dense, h1)
        self.bilstm = nn.LSTM(h1, h2, bidirectional=True)
        self.bn = _bn(2 * h2)
        self.fc_out = nn.Linear(2 * h2, sd["fc_out.weight"].shape[0])

    def logits(self, x):
        a = self.fc_in(x)
        h1, _ = self.lstm(a)
        h2, _ = self.bilstm(h1)
        return self.fc_out(_per_frame(self.bn, h2))

    def forward(self, x):
        return torch.softmax(self.logits(x), dim=-1)


class PhaseDiscriminator(nn.Module):
    """classes + F0 -> Dense(relu) -> BiLSTM -> Dense(1) on both final states."""

    def __init__(self, sd):
        super().__init__()
        dense, inputs = sd["fc_in.weight"].shape
        hidden = sd["bilstm.weight_hh_l0"].shape[1]
        self.fc_in = nn.Linear(inputs, dense)
        self.bilstm = nn.LSTM(dense, hidden, bidirectional=True)
        self.fc_out = nn.Linear(2 * hidden, 1)

    def forward(self, x):
        _, (h_n, _) = self.bilstm(torch.relu(self.fc_in(x)))
        return self.fc_out(torch.cat([h_n[0], h_n[1]], dim=1)).squeeze(1)


class MotionDiscriminator(nn.Module):
    """F inputs -> Dense(relu) -> LSTM -> Dense(1) on the final state (also the displacement one)."""

    def __init__(self, sd):
        super().__init__()
        dense, inputs = sd["fc_in.weight"].shape
        hidden = sd["lstm.weight_hh_l0"].shape[1]
        self.fc_in = nn.Linear(inputs, dense)
        self.lstm = nn.LSTM(dense, hidden)
        self.fc_out = nn.Linear(hidden, 1)

    def forward(self, x):
        _, (h_n, _) = self.lstm(torch.relu(self.fc_in(x)))
        return self.fc_out(h_n[0]).squeeze(1)


class MinibatchDiscrimination(nn.Module):
    """Salimans et al. 2016 (paper eq. 2): out = [x | o], o[i,k] = sum_{j != i} exp(-|M_ik - M_jk|_1)."""

    def __init__(self, inputs, kernels, dims):
        super().__init__()
        self.weight = nn.Parameter(torch.zeros(inputs, kernels, dims))

    def forward(self, x):
        A, K, C = self.weight.shape
        m = (x @ self.weight.reshape(A, K * C)).reshape(-1, K, C)
        d = (m.unsqueeze(0) - m.unsqueeze(1)).abs().sum(dim=3)  # (B, B, K)
        o = torch.exp(-d).sum(dim=1) - 1.0                      # without j == i (exp(0) = 1)
        return torch.cat([x, o], dim=1)


class MinibatchDiscriminator(nn.Module):
    """Minibatch discrimination -> Dense(relu) -> (dropout) -> Dense(relu) -> Dense(1) (Figure 6
    b's caption). Its samples ([minibatch_discriminator] input): each sequence's frames flattened
    ("window"), or each frame, compared with the other sequences' frames of its time step, the
    hidden features averaged over the frames before the output ("frames": the first layer's
    weight has one frame's 63 rows). The first dense layer sees [x | o] (raw_input) or o alone
    (its weight then has as many columns as there are kernels)."""

    def __init__(self, sd):
        super().__init__()
        self.minibatch = MinibatchDiscrimination(*sd["minibatch.weight"].shape)
        dense, wide = sd["fc_in.weight"].shape
        hidden = sd["fc_hidden.weight"].shape[0]
        self.raw = wide != sd["minibatch.weight"].shape[1]
        self.fc_in = nn.Linear(wide, dense)
        self.fc_hidden = nn.Linear(dense, hidden)
        self.fc_out = nn.Linear(hidden, 1)

    def _features(self, rows):
        f = self.minibatch(rows)
        if not self.raw:
            f = f[:, rows.shape[1]:]
        return torch.relu(self.fc_hidden(torch.relu(self.fc_in(f))))

    def forward(self, x):
        T, B, F = x.shape
        if self.minibatch.weight.shape[0] == F:  # per frame
            return self.fc_out(torch.stack([self._features(x[t]) for t in range(T)]).mean(dim=0)).squeeze(1)
        rows = x.permute(1, 0, 2).reshape(B, T * F)
        return self.fc_out(self._features(rows)).squeeze(1)


def frame_offsets(x):
    """Per frame, frame t minus frame t - 1 along time (dim 0); the first frame 0."""
    out = torch.zeros_like(x)
    out[1:] = x[1:] - x[:-1]
    return out


def classifier_inputs(motion, speech, arm_columns, pitch=True):
    """The phase classifier's input from motion (T, B, 63) and speech (T, B, 27, F0 last):
    the offsets of the arm columns (48), then F0 when pitch (paper §4.2, Tables 2 and 3)."""
    offsets = frame_offsets(motion[:, :, arm_columns])
    return torch.cat([offsets, speech[:, :, -1:]], dim=2) if pitch else offsets


def classifier_pitch(config_text):
    """[phase_classifier] pitch of a checkpoint's stored config (default true)."""
    try:
        config = tomllib.loads(config_text)
    except tomllib.TOMLDecodeError:
        return True
    return bool(config.get("phase_classifier", {}).get("pitch", True))


CLASSES = {
    "generator": Generator,
    "phase_classifier": PhaseClassifier,
    "phase_discriminator": PhaseDiscriminator,
    "motion_discriminator": MotionDiscriminator,
    "displacement_discriminator": MotionDiscriminator,
    "minibatch_discriminator": MinibatchDiscriminator,
}


FORMAT_VERSION = "2"


def load_networks(path, with_metadata=False):
    """{name: module} for every network of a gesturecl checkpoint, float64, eval mode (and the
    metadata when asked)."""
    tensors, metadata = safetensors_io.load_with_metadata(path)
    if metadata.get("format") != "gesturecl-checkpoint":
        raise ValueError(f"{path}: not a gesturecl checkpoint")
    if metadata.get("format_version") != FORMAT_VERSION:
        raise ValueError(f"{path}: format version {metadata.get('format_version')!r}; this script reads "
                         f"version {FORMAT_VERSION} (version 1 had a minibatch discriminator without its "
                         f"second feed-forward layer)")
    out = {}
    for name in metadata["networks"].split(","):
        prefix = name + "."
        sd = {k[len(prefix):]: v for k, v in tensors.items() if k.startswith(prefix)}
        module = CLASSES[name](sd).double()
        for key in list(module.state_dict()):
            if key.endswith("num_batches_tracked"):
                sd[key] = torch.tensor(0)
        module.load_state_dict(sd, strict=True)
        out[name] = module.eval()
    return (out, metadata) if with_metadata else out


def summary(path):
    for name, module in load_networks(path).items():
        count = sum(p.numel() for p in module.parameters())
        print(f"{name}: {count:,} parameters")
        for child_name, child in module.named_children():
            print(f"  {child_name}: {child}")


def _check(label, got, want, abs_tol, rel_tol):
    got = got.reshape(want.shape)
    err = (got - want).abs()
    bad = err > abs_tol + rel_tol * want.abs()
    print(f"{label}: {want.numel()} values, largest |ours - torch| {err.max().item():.3g}, "
          f"{int(bad.sum())} outside {abs_tol} + {rel_tol}|torch|")
    return bool(bad.any())


def compare(path, inputs_path, outputs_path, abs_tol, rel_tol):
    networks, metadata = load_networks(path, with_metadata=True)
    inputs = safetensors_io.load(inputs_path)
    ours = safetensors_io.load(outputs_path)
    failed = False
    for name, module in networks.items():
        if name + ".x" not in inputs:
            continue
        with torch.no_grad():
            want = module(inputs[name + ".x"])
        failed = _check(name, ours[name + ".out"], want, abs_tol, rel_tol) or failed
    if "motion" in inputs and "phase_classifier" in networks:
        pitch = classifier_pitch(metadata.get("config", ""))
        columns = inputs["arm_columns"].long()
        x = classifier_inputs(inputs["motion"], inputs["speech"], columns, pitch)
        with torch.no_grad():
            want = networks["phase_classifier"](x)
        label = f"phase_classifier from motion (pitch {'on' if pitch else 'off'}, {x.shape[2]} inputs)"
        failed = _check(label, ours["phase_classifier.from_motion"], want, abs_tol, rel_tol) or failed
    return 1 if failed else 0


# train/steps.hpp's Slot.
SLOT_CLASSIFIER, SLOT_MSE, SLOT_CONTINUITY, SLOT_FINGER = 0, 1, 2, 3
SLOT_DISC_LOSS, SLOT_DISC_ACC, SLOT_GEN_LOSS, SLOT_VELOCITY = 4, 12, 20, 24
ADVERSARIES = ["phase", "motion", "minibatch", "displacement"]
DISCRIMINATOR = {"phase": "phase_discriminator", "motion": "motion_discriminator",
                 "minibatch": "minibatch_discriminator", "displacement": "displacement_discriminator"}


class StepTwin:
    """train/steps.hpp in PyTorch: each step from fresh copies of the checkpoint's networks."""

    def __init__(self, checkpoint, batch_path):
        self.checkpoint = checkpoint
        batch = safetensors_io.load_with_metadata(batch_path)
        self.batch, meta = batch
        self.lr = float(meta["lr"])
        self.w_mse, self.w_cont, self.w_finger = (float(meta[k]) for k in
                                                  ("mse_weight", "continuity_weight", "finger_weight"))
        # The velocity terms of the MSE step ([train.pretrain]) and the objective step.
        self.w_vel_pre, self.w_vel = (float(meta.get(k, "0")) for k in ("pretrain_velocity_weight", "velocity_weight"))
        self.speech, self.motion = self.batch["speech"], self.batch["motion"]
        self.labels = self.batch["labels"].long()
        self.columns = self.batch["arm_columns"].long()
        self.pairs = self.batch["finger_pairs"].long().reshape(-1, 2)
        self.std = self.batch["motion_std"]
        self.weights = self.batch["weights"]
        _, metadata = load_networks(checkpoint, with_metadata=True)
        self.pitch = classifier_pitch(metadata.get("config", ""))

    def fresh(self):
        nets = load_networks(self.checkpoint)
        for name, module in nets.items():
            # The step's own training mode; the frozen classifier is set per use.
            module.train(name != "phase_classifier")
        return nets

    def sgd(self, module, loss, tag, call, name, grads):
        module.zero_grad()
        loss.backward()
        with torch.no_grad():
            for pname, p in module.named_parameters():
                grads[f"{tag}.{call}.{name}.{pname}"] = p.grad.detach().clone()
                p -= self.lr * p.grad

    def adversary_input(self, nets, adversary, y):
        if adversary == "minibatch":
            return y
        if adversary == "motion":
            return torch.cat([y, self.speech], dim=2)
        if adversary == "displacement":
            return frame_offsets(y[:, :, self.columns])
        classifier = nets["phase_classifier"].eval()  # frozen: inference mode, gradients pass
        p = classifier(classifier_inputs(y, self.speech, self.columns, self.pitch))
        return torch.cat([p, self.speech[:, :, -1:]], dim=2)

    def continuity(self, y):
        if y.shape[1] < 2:
            return y.sum() * 0
        return ((y[0, 1:] - y[-1, :-1]) ** 2).mean()

    def velocity(self, y):
        return ((frame_offsets(y) - frame_offsets(self.motion)) ** 2).mean()

    def finger(self, y):
        fake, real = y * self.std, self.motion * self.std
        tips, wrists = self.pairs[:, 0], self.pairs[:, 1]
        def offsets(x):
            x = x.reshape(x.shape[0], x.shape[1], -1, 3)
            return x[:, :, tips] - x[:, :, wrists]
        return ((offsets(fake) - offsets(real)) ** 2).mean()

    def run(self):
        """{gradient name: tensor} and {step: {slot: value}} of every step."""
        bce = nn.functional.binary_cross_entropy_with_logits
        grads, values = {}, {}
        # Classifier (§4.2): training mode, cross-entropy over the annotated frames.
        nets = self.fresh()
        cls = nets["phase_classifier"].train()
        logits = cls.logits(classifier_inputs(self.motion, self.speech, self.columns, self.pitch))
        loss = nn.functional.cross_entropy(logits.reshape(-1, logits.shape[2]), self.labels.reshape(-1),
                                           ignore_index=-1)
        self.sgd(cls, loss, "classifier", 0, "phase_classifier", grads)
        values["classifier"] = {SLOT_CLASSIFIER: loss.item()}
        # MSE (§5.2, eq. 1).
        nets = self.fresh()
        g = nets["generator"]
        y = g(self.speech)
        mse, vel = ((y - self.motion) ** 2).mean(), self.velocity(y)
        self.sgd(g, mse + self.w_vel_pre * vel, "mse", 0, "generator", grads)
        values["mse"] = {SLOT_MSE: mse.item()}
        if self.w_vel_pre > 0:
            values["mse"][SLOT_VELOCITY] = vel.item()
        # Each discriminator (§6): real windows against 1, one update; generated ones against 0.
        for k, adversary in enumerate(ADVERSARIES):
            nets = self.fresh()
            tag, name = f"disc_{adversary}", DISCRIMINATOR[adversary]
            d = nets[name]
            with torch.no_grad():
                y = nets["generator"](self.speech)
            v = {}
            for fake, (x_motion, target) in enumerate([(self.motion, 1.0), (y, 0.0)]):
                with torch.no_grad():
                    x = self.adversary_input(nets, adversary, x_motion)
                logits = d(x)
                loss = bce(logits, torch.full_like(logits, target))
                v[SLOT_DISC_LOSS + 2 * k + fake] = loss.item()
                v[SLOT_DISC_ACC + 2 * k + fake] = ((logits > 0) == (target > 0.5)).double().mean().item()
                self.sgd(d, loss, tag, fake, name, grads)
            values[tag] = v
        # eq. 3: the generator against all four, through the frozen classifier.
        nets = self.fresh()
        g = nets["generator"]
        y = g(self.speech)
        total, v = 0, {}
        for k, adversary in enumerate(ADVERSARIES):
            logits = nets[DISCRIMINATOR[adversary]](self.adversary_input(nets, adversary, y))
            loss = bce(logits, torch.ones_like(logits))
            v[SLOT_GEN_LOSS + k] = loss.item()
            total = total + self.weights[k] * loss
        self.sgd(g, total, "generator", 0, "generator", grads)
        values["generator"] = v
        # §7.2: MSE + continuity (eq. 4) + fingers (eq. 5, on de-normalised positions).
        nets = self.fresh()
        g = nets["generator"]
        y = g(self.speech)
        mse, cont, fing, vel = ((y - self.motion) ** 2).mean(), self.continuity(y), self.finger(y), self.velocity(y)
        self.sgd(g, self.w_mse * mse + self.w_cont * cont + self.w_finger * fing + self.w_vel * vel, "objective", 0,
                 "generator", grads)
        values["objective"] = {SLOT_MSE: mse.item(), SLOT_CONTINUITY: cont.item(), SLOT_FINGER: fing.item()}
        if self.w_vel > 0:
            values["objective"][SLOT_VELOCITY] = vel.item()
        return grads, values


def steps(checkpoint, batch_path, ours_path, abs_tol, rel_tol):
    grads, values = StepTwin(checkpoint, batch_path).run()
    ours = safetensors_io.load(ours_path)
    failed = False
    for tag, slots in values.items():
        got = ours[f"{tag}.values"]
        for slot, want in slots.items():
            failed = _check(f"{tag} value[{slot}]", got[slot:slot + 1], torch.tensor([want], dtype=torch.float64),
                            abs_tol, rel_tol) or failed
    missing = [k for k in grads if k not in ours]
    extra = [k for k in ours if not k.endswith(".values") and k not in grads]
    for k in missing:
        print(f"{k}: PyTorch has this gradient, gesturecl did not record it")
    for k in extra:
        print(f"{k}: gesturecl recorded this gradient, PyTorch has no such parameter")
    worst = {}
    for k, want in grads.items():
        if k in ours:
            got = ours[k].reshape(want.shape)
            bad = (got - want).abs() > abs_tol + rel_tol * want.abs()
            step = k.split(".")[0]
            err = (got - want).abs().max().item()
            if bad.any():
                print(f"{k}: {int(bad.sum())} of {want.numel()} outside {abs_tol} + {rel_tol}|torch|, largest "
                      f"|ours - torch| {err:.3g}")
                failed = True
            worst[step] = max(worst.get(step, 0.0), err)
    for step, err in worst.items():
        n = sum(1 for k in grads if k.startswith(step + "."))
        print(f"{step}: {n} gradients, largest |ours - torch| {err:.3g}")
    return 1 if failed or missing or extra else 0


class TimedTwin(StepTwin):
    """The benchmarked steps, in float32 with real optimizers, on a random batch."""

    def __init__(self, checkpoint, batch):
        self.checkpoint = checkpoint
        nets, metadata = load_networks(checkpoint, with_metadata=True)
        self.pitch = classifier_pitch(metadata.get("config", ""))
        self.nets = {name: module.float() for name, module in nets.items()}
        classes = self.nets["phase_classifier"].fc_out.out_features
        g = torch.Generator().manual_seed(7)
        T = self.nets["minibatch_discriminator"].minibatch.weight.shape[0] // 63  # its flattened frames
        self.speech = torch.randn(T, batch, 27, generator=g)
        self.motion = torch.randn(T, batch, 63, generator=g)
        self.labels = torch.randint(0, classes, (T, batch), generator=g)
        self.columns = torch.arange(15, 63)  # the 16 arm and hand joints (config/model_skeleton.hpp)
        self.pairs = torch.tensor([[w + t, w] for w in (7, 15) for t in range(1, 6)])
        self.std = torch.ones(63)
        self.weights = torch.tensor([2.0, 4.0, 4.0, 1.0]) / 11.0
        self.w_mse, self.w_cont, self.w_finger = 1.0, 1.0, 0.01

    def classifier_step(self, opt):
        cls = self.nets["phase_classifier"].train()
        logits = cls.logits(classifier_inputs(self.motion, self.speech, self.columns, self.pitch))
        loss = nn.functional.cross_entropy(logits.reshape(-1, logits.shape[2]), self.labels.reshape(-1))
        opt.zero_grad()
        loss.backward()
        opt.step()

    def mse_step(self, opt):
        g = self.nets["generator"].train()
        loss = ((g(self.speech) - self.motion) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()

    def adversarial_pair(self, gen_opt, disc_opts):
        bce = nn.functional.binary_cross_entropy_with_logits
        nets, g = self.nets, self.nets["generator"].train()
        for s in range(2):
            y = g(self.speech)
            for k, adversary in enumerate(ADVERSARIES):
                d = nets[DISCRIMINATOR[adversary]].train()
                for x_motion, target in ((self.motion, 1.0), (y.detach(), 0.0)):
                    with torch.no_grad():
                        x = self.adversary_input(nets, adversary, x_motion)
                    logits = d(x)
                    disc_opts[k].zero_grad()
                    bce(logits, torch.full_like(logits, target)).backward()
                    disc_opts[k].step()
            discriminators = [nets[DISCRIMINATOR[a]] for a in ADVERSARIES] + [nets["phase_classifier"]]
            for d in discriminators:
                d.requires_grad_(False)
            total = 0
            for k, adversary in enumerate(ADVERSARIES):
                logits = nets[DISCRIMINATOR[adversary]](self.adversary_input(nets, adversary, y))
                total = total + self.weights[k] * bce(logits, torch.ones_like(logits))
            gen_opt.zero_grad()
            total.backward()
            gen_opt.step()
            for d in discriminators:
                d.requires_grad_(True)
            if s == 1:
                y = g(self.speech)
                loss = (self.w_mse * ((y - self.motion) ** 2).mean() + self.w_cont * self.continuity(y) +
                        self.w_finger * self.finger(y))
                gen_opt.zero_grad()
                loss.backward()
                gen_opt.step()


def time_steps(checkpoint, batch, threads, repeats):
    import statistics
    import time
    torch.set_num_threads(threads)
    twin = TimedTwin(checkpoint, batch)
    nets = twin.nets
    cases = {
        "classifier": (lambda opt: lambda: twin.classifier_step(opt))(
            torch.optim.Adam(nets["phase_classifier"].parameters(), lr=1e-3)),
        "mse_pretrain": (lambda opt: lambda: twin.mse_step(opt))(torch.optim.Adam(nets["generator"].parameters(), lr=1e-3)),
        "adversarial_pair": (lambda g, d: lambda: twin.adversarial_pair(g, d))(
            torch.optim.RMSprop(nets["generator"].parameters(), lr=5e-5, alpha=0.9, eps=1e-7),
            [torch.optim.RMSprop(nets[DISCRIMINATOR[a]].parameters(), lr=1e-4, alpha=0.9, eps=1e-7)
             for a in ADVERSARIES]),
    }
    print(f"PyTorch {torch.__version__}, {torch.get_num_threads()} threads, BLAS: "
          f"{torch.__config__.show().count('BLAS_INFO') and torch.__config__.show().split('BLAS_INFO=')[1].split(',')[0]}, "
          f"batch {batch}")
    for name, step in cases.items():
        step()  # warm-up
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            step()
            times.append(time.perf_counter() - start)
        print(f"train_step/{name}/B:{batch}  {statistics.median(times) * 1e3:.1f} ms (median of {repeats}, "
              f"min {min(times) * 1e3:.1f})")
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("summary")
    s.add_argument("checkpoint")
    c = sub.add_parser("compare")
    c.add_argument("checkpoint")
    c.add_argument("inputs")
    c.add_argument("outputs")
    c.add_argument("--abs", type=float, default=1e-4)
    c.add_argument("--rel", type=float, default=1e-3)
    t = sub.add_parser("steps")
    t.add_argument("checkpoint")
    t.add_argument("batch")
    t.add_argument("ours")
    t.add_argument("--abs", type=float, default=1e-5)
    t.add_argument("--rel", type=float, default=1e-3)
    m = sub.add_parser("time")
    m.add_argument("checkpoint")
    m.add_argument("--batch", type=int, default=32)
    m.add_argument("--threads", type=int, default=2)
    m.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    if args.command == "time":
        return time_steps(args.checkpoint, args.batch, args.threads, args.repeats)
    if args.command == "steps":
        return steps(args.checkpoint, args.batch, args.ours, args.abs, args.rel)
    if args.command == "summary":
        summary(args.checkpoint)
        return 0
    return compare(args.checkpoint, args.inputs, args.outputs, args.abs, args.rel)


if __name__ == "__main__":
    sys.exit(main())
