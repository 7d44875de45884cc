"""The independent MFCC of the feature test: torchaudio (Debian's python3-torchaudio), configured
as data/features.hpp describes ours. Run with /usr/bin/python3.

usage: torchaudio_mfcc.py IN.f32 OUT.f32 SAMPLE_RATE WINDOW HOP FFT MELS COEFFS LIFTER MEL_LOW MEL_HIGH PREEMPH
IN holds float32 samples (mono, at SAMPLE_RATE); OUT receives (frames, COEFFS) float32.
torchaudio.transforms.MFCC has no pre-emphasis and no lifter, so both are applied here around it;
its power spectrogram is not normalised and its log is log(mel + 1e-6), as ours. Our frame t is
centred on sample t * HOP; torch.stft places a window shorter than the FFT in the middle of each
FFT frame, so the pre-emphasised signal is padded by WINDOW / 2 + (FFT - WINDOW) / 2 zeros to
give the same frames as ours.
"""
import math
import sys

import numpy as np
import torch
import torchaudio


def main():
    src, dst = sys.argv[1:3]
    sr, win, hop, nfft, mels, coeffs, lifter = (int(v) for v in sys.argv[3:10])
    lo, hi, pre = (float(v) for v in sys.argv[10:13])
    x = torch.from_numpy(np.fromfile(src, dtype=np.float32).astype(np.float64))
    y = torch.cat([x[:1], x[1:] - pre * x[:-1]])
    # Ours centres frame t on sample t*hop: frame t covers [t*hop - win/2, t*hop + win/2), zeros
    # outside the signal, for every centre inside the signal (1 + (N - 1) // hop frames).
    # torch.stft centres a window shorter than n_fft inside the n_fft frame, so pad by
    # (n_fft - win) / 2 more on each side.
    frames = 1 + (len(x) - 1) // hop
    pad = (nfft - win) // 2
    y = torch.nn.functional.pad(y, (win // 2 + pad, win // 2 + nfft - win - pad))
    mfcc = torchaudio.transforms.MFCC(
        sample_rate=sr, n_mfcc=coeffs, dct_type=2, norm="ortho", log_mels=True,
        melkwargs=dict(n_fft=nfft, win_length=win, hop_length=hop, n_mels=mels, f_min=lo, f_max=hi,
                       window_fn=lambda n, **kw: torch.hamming_window(n, periodic=False, **kw),
                       power=2.0, center=False, mel_scale="htk", norm=None),
    ).double()
    c = mfcc(y).T[:frames]  # (frames, coeffs)
    n = torch.arange(coeffs, dtype=torch.float64)
    c = c * (1.0 + 0.5 * lifter * torch.sin(math.pi * n / lifter))
    c.numpy().astype(np.float32).tofile(dst)


if __name__ == "__main__":
    main()
