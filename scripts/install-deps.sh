#!/usr/bin/env bash
# Installs the Debian 12 packages gesturecl needs — the one list, used by `make demo`, `make test`
# and CI. Two sets: the runtime set builds gesturecl and runs every command; the development set
# adds the tests, the benchmarks' peers, the references and the browser. Installs only what is
# missing (nothing at all when everything is present), never asks questions, and works without a
# terminal.
#   scripts/install-deps.sh                      install what is missing of both sets
#   scripts/install-deps.sh --runtime            only the runtime set (then make runtime)
#   scripts/install-deps.sh [--runtime] --list   print the package list and exit
set -euo pipefail

# What building and running every command needs (synth, prepare, train, generate, eval, view,
# render, conformance, devices): a user who only trains and generates needs no more.
runtime=(
  # build
  cmake make g++ pkg-config
  # OpenCL: the ICD loader, headers, the Khronos C++ bindings, PoCL (CPU driver), clinfo
  ocl-icd-opencl-dev opencl-c-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  # host libraries
  libeigen3-dev libcli11-dev nlohmann-json3-dev libtomlplusplus-dev
  # the data pipeline: audio I/O and resampling, FFT, pitch, motion import, annotation XML
  libsndfile1-dev libsamplerate0-dev libfftw3-dev libaubio-dev libassimp-dev libpugixml-dev
  # the speech of the synthetic corpus (gesturecl synth)
  espeak-ng
  # the viewer page (gesturecl view: three.js to inline), the plots of gesturecl eval --plots
  # and the frames of gesturecl render (matplotlib, numpy), the video's encoder (ffmpeg)
  libjs-three python3 python3-numpy python3-matplotlib ffmpeg
)
# What the tests, the benchmarks and their peers and references need (make test, make demo's
# real recording, CI).
development=(
  # oclgrind: the OpenCL simulator the memory/race tests run on
  oclgrind
  # Mesa's rusticl (llvmpipe on the CPU): the second driver the rusticl tests run on, through a
  # private vendors folder (tests/drivers/run_rusticl.sh); without RUSTICL_ENABLE it shows no
  # device, so the default selection is unchanged
  mesa-opencl-icd
  # real recordings and motion capture for the data tests and make demo (alsa-utils: its spoken
  # speaker-test clips, a female voice), and their independent references (SPTK's RAPT and Praat
  # for F0, torchaudio for MFCCs)
  pocketsphinx-testdata alsa-utils assimp-testmodels sptk praat python3-torchaudio
  # the numeric peer of the conformance tests: PyTorch (CPU, float64), run with /usr/bin/python3
  python3-torch
  # the BLAS PyTorch runs on: OpenBLAS (3.4-5x faster than the reference BLAS for the
  # training-step peer, bench/training_step_bench.cpp vs gesturecl_torch.py time)
  libopenblas0-pthread
  # headless Chromium for the viewer page's test
  chromium
  # tests and benchmarks; clang with its runtime for the libFuzzer targets (scripts/fuzz.sh)
  googletest libgtest-dev libbenchmark-dev clang libclang-rt-14-dev
  # Google Benchmark's compare.py (needs SciPy), the absolute-time view beside
  # scripts/bench_compare.py
  libbenchmark-tools python3-scipy
  # the CPU peer of the recurrent benchmarks: oneDNN (optional for the build, wanted for figures)
  libdnnl-dev
  # data-parallel training (mpirun -np N gesturecl train, the ctest label mpi): OpenMPI, found
  # by CMake's FindMPI; a build without it trains in one process as before
  openmpi-bin libopenmpi-dev
)

packages=("${runtime[@]}" "${development[@]}")
case "${1:-}" in
  --runtime) packages=("${runtime[@]}"); shift ;;
  "" | --list) ;;
  *) echo "install-deps: unknown option '$1' (--runtime, --list)" >&2; exit 2 ;;
esac

if [ "${1:-}" = "--list" ] || [ "${2:-}" = "--list" ]; then printf '%s\n' "${packages[@]}"; exit 0; fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo="sudo"
  else
    echo "install-deps: missing packages (${missing[*]}); run as root or install sudo" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" </dev/null
