include(GoogleTest)

# What every test binary shares: the test device, the tolerance helper.
add_library(gesturecl_test_support STATIC test_context.cpp tolerance.cpp)
target_compile_features(gesturecl_test_support PUBLIC cxx_std_17)
target_include_directories(gesturecl_test_support PUBLIC "${PROJECT_SOURCE_DIR}")
# Tests that read the source tree (configs, scripts) find it here (tests/test_files.hpp).
target_compile_definitions(gesturecl_test_support PUBLIC GESTURECL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(gesturecl_test_support PUBLIC gesturecl::nn gesturecl::conformance GTest::gtest
                      PRIVATE gesturecl::warnings)

# gesturecl_add_test(<name> SOURCES <files...> [LABELS <labels...>])
# One GoogleTest binary; every TEST becomes its own ctest test carrying the labels.
function(gesturecl_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE gesturecl_test_support GTest::gtest_main
                                        gesturecl::warnings)
  # The build's own cache folder (below), so that no test reads a developer's built programs.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                       PROPERTIES LABELS "${ARG_LABELS}"
                                  ENVIRONMENT "GESTURECL_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/test-cache")
endfunction()

# Test binaries re-run on the oclgrind simulator, which fails the run on any invalid access,
# data race or uninitialised read that it logs (oclgrind itself exits 0 on those). oclgrind is
# slow (about 100x PoCL), so kernel tests run on a reduced sweep chosen by a gtest filter.
find_program(OCLGRIND_EXECUTABLE oclgrind)
if(NOT OCLGRIND_EXECUTABLE)
  message(STATUS "oclgrind not found: the oclgrind tests are not registered")
endif()
function(gesturecl_add_oclgrind_test name target filter)
  if(OCLGRIND_EXECUTABLE)
    add_test(NAME ${name}
             COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/oclgrind/run_oclgrind.sh"
                     $<TARGET_FILE:${target}> "--gtest_filter=${filter}")
    set_tests_properties(${name} PROPERTIES LABELS "oclgrind" TIMEOUT 900)
  endif()
endfunction()

gesturecl_add_test(backend_test
    SOURCES backend_device_test.cpp backend_buffer_test.cpp backend_kernel_test.cpp program_cache_test.cpp
            fault_test.cpp
    LABELS backend)
gesturecl_add_test(gemm_test SOURCES gemm_test.cpp LABELS kernels)
gesturecl_add_test(dropout_test SOURCES dropout_test.cpp LABELS kernels)
gesturecl_add_test(lstm_test SOURCES lstm_test.cpp LABELS kernels)
gesturecl_add_test(bilstm_test SOURCES bilstm_test.cpp LABELS kernels)
gesturecl_add_test(gru_test SOURCES gru_test.cpp LABELS kernels)
gesturecl_add_test(rnn_activation_test SOURCES rnn_activation_test.cpp LABELS kernels)
gesturecl_add_test(minibatch_test SOURCES minibatch_test.cpp LABELS kernels)
gesturecl_add_test(dense_test SOURCES dense_test.cpp LABELS kernels)
gesturecl_add_test(batchnorm_test SOURCES batchnorm_test.cpp LABELS kernels)
gesturecl_add_test(softmax_test SOURCES softmax_test.cpp LABELS kernels)
gesturecl_add_test(loss_test SOURCES loss_test.cpp LABELS kernels)
gesturecl_add_test(sequence_test SOURCES sequence_test.cpp LABELS kernels)
gesturecl_add_test(reduce_test SOURCES reduce_test.cpp LABELS kernels)
gesturecl_add_test(optim_test SOURCES optim_test.cpp LABELS kernels)
gesturecl_add_test(conformance_test SOURCES conformance_test.cpp LABELS kernels)
gesturecl_add_test(tune_test SOURCES tune_test.cpp LABELS kernels)
target_link_libraries(tune_test PRIVATE gesturecl::tune nlohmann_json::nlohmann_json)
target_link_libraries(conformance_test PRIVATE nlohmann_json::nlohmann_json)
gesturecl_add_test(networks_test SOURCES networks_test.cpp LABELS networks)
gesturecl_add_test(config_test SOURCES config_test.cpp LABELS networks)
target_link_libraries(config_test PRIVATE gesturecl::train)
gesturecl_add_test(train_test SOURCES train_test.cpp LABELS train)
target_link_libraries(train_test PRIVATE gesturecl::eval)
gesturecl_add_test(eval_test SOURCES eval_test.cpp LABELS train)
target_link_libraries(eval_test PRIVATE gesturecl::eval)
gesturecl_add_test(generate_test SOURCES generate_test.cpp LABELS app)
target_link_libraries(generate_test PRIVATE gesturecl::eval PkgConfig::SNDFILE)
gesturecl_add_test(stream_test SOURCES stream_test.cpp LABELS app)
target_link_libraries(stream_test PRIVATE gesturecl::eval PkgConfig::SNDFILE)
gesturecl_add_test(train_torch_test SOURCES train_torch_test.cpp LABELS "train;torch")
target_link_libraries(train_torch_test PRIVATE gesturecl::train)
gesturecl_add_test(networks_torch_test SOURCES networks_torch_test.cpp LABELS "networks;torch")
gesturecl_add_test(features_test SOURCES features_test.cpp LABELS data)
target_link_libraries(features_test PRIVATE gesturecl::data PkgConfig::SNDFILE)
gesturecl_add_test(motion_test SOURCES motion_test.cpp LABELS data)
target_link_libraries(motion_test PRIVATE gesturecl::data)
gesturecl_add_test(joint_map_test SOURCES joint_map_test.cpp LABELS data)
target_link_libraries(joint_map_test PRIVATE gesturecl::train)
gesturecl_add_test(phases_test SOURCES phases_test.cpp LABELS data)
target_link_libraries(phases_test PRIVATE gesturecl::data)
gesturecl_add_test(dataset_test SOURCES dataset_test.cpp LABELS data)
target_link_libraries(dataset_test PRIVATE gesturecl::train PkgConfig::SNDFILE)
gesturecl_add_test(hostile_input_test SOURCES hostile_input_test.cpp LABELS data)
target_link_libraries(hostile_input_test PRIVATE gesturecl::train PkgConfig::SNDFILE)
gesturecl_add_test(synth_test SOURCES synth_test.cpp LABELS data)
target_link_libraries(synth_test PRIVATE gesturecl::train)
# The sweep of synthetic takes over seeds and lengths: its first 14 seeds by default (about
# 20 s); GESTURECL_SYNTH_SEEDS=50 build/tests/synth_sweep_test runs all 50 (about 4 minutes).
gesturecl_add_test(synth_sweep_test SOURCES synth_sweep_test.cpp LABELS "data;slow")
target_link_libraries(synth_sweep_test PRIVATE gesturecl::data)
gesturecl_add_test(torch_conformance_test SOURCES torch_conformance_test.cpp LABELS "kernels;torch")

# The reduced sweeps on oclgrind: one plain and one dropout shape per recurrent layer, small
# GEMM and minibatch shapes, and the RNG.
gesturecl_add_oclgrind_test(backend_oclgrind backend_test "*")
# M33_N93_K33 runs whole 6 x 32 GEMM tiles and whole 16 x 16 transpose blocks beside edges.
gesturecl_add_oclgrind_test(gemm_oclgrind gemm_test "*M7_N93_K33*:*M33_N7_K1*:*M33_N93_K33*:*Nn*panels_M128_N512_K9*:Gemm.*:TensorOps.*:-*NtDot*")
# gemm_nt_dot with oclgrind's uninitialised-value check off: that check crashes (a segfault in
# oclgrind 21.10's Uninitialized plugin) on this kernel's loop; bounds and races stay checked.
gesturecl_add_oclgrind_test(gemm_nt_dot_oclgrind gemm_test "*NtDot*M7_N93_K33*:*NtDot*M33_N7_K1*:*NtDot*M33_N93_K33*:*NtDot*k_blocks*")
# (run_oclgrind.sh runs the CPU kernel family unless a test sets GESTURECL_KERNEL_FAMILY.)
if(TARGET gemm_test AND OCLGRIND_EXECUTABLE)
  set_tests_properties(gemm_nt_dot_oclgrind PROPERTIES ENVIRONMENT "OCLGRIND_UNINITIALIZED=0")
endif()
# The SIMT shape of the GEMM on oclgrind: its barriers and local memory, races included.
gesturecl_add_oclgrind_test(gemm_simt_oclgrind gemm_test "*M7_N93_K33*:*M33_N7_K1*:*M33_N93_K33*:Gemm.*:-*NtDot*")
if(OCLGRIND_EXECUTABLE)
  set_tests_properties(gemm_simt_oclgrind PROPERTIES ENVIRONMENT "GESTURECL_KERNEL_FAMILY=simt")
endif()
gesturecl_add_oclgrind_test(dropout_oclgrind dropout_test "Philox.*:*MaskIsIndependent*:*ApplySequence*")
gesturecl_add_oclgrind_test(minibatch_oclgrind minibatch_test "*N3_A7_K3_C5*:*N7_A33_K7_C3*:*N21_A7_K3_C5_groups7*")
set(oclgrind_rnn_cases "*T3_B3_I7_H3*:*T6_B7_I33_H33_dropout*")
# The SIMT steps run at the sweep's shapes in both forms (rnn.cl's RNN_SIMT_LOCAL): read directly
# with the sweep's cases, staged through local memory (barriers, races) at a fused-step shape
# with batch and width tails of the work-groups.
gesturecl_add_oclgrind_test(lstm_oclgrind lstm_test "${oclgrind_rnn_cases}:*SimtStaged*T4_B3_I33_H32_dropout*")
# The GRU's fused forward and backward steps (H 32, B 5: a row tail, dropout; B 3: many forward
# steps a launch, gru_forward_steps), in the CPU shape
# and both SIMT forms (GruFusedStep holds all three). The LSTM's CPU-shaped fused
# forward step stays out: oclgrind 21.10 reports the .hi half of its float16 accumulators as
# uninitialised (row 0 too, whose values PoCL, rusticl and the references agree on).
gesturecl_add_oclgrind_test(gru_oclgrind gru_test "${oclgrind_rnn_cases}:*GruFusedStep*T4_B5_I33_H32_dropout*:*GruFusedStep.BackwardMatchesReference*T4_B3_I9_H32*")
gesturecl_add_oclgrind_test(bilstm_oclgrind bilstm_test "${oclgrind_rnn_cases}")
gesturecl_add_oclgrind_test(dense_oclgrind dense_test "*N3_I7_O3_*:*N7_I3_O33_relu*:*N7_I3_O33_tanh*")
gesturecl_add_oclgrind_test(batchnorm_oclgrind batchnorm_test "*R3_F7*:*R33_F3*")
gesturecl_add_oclgrind_test(softmax_oclgrind softmax_test "*rows3_C4*:*rows7_C6*")
gesturecl_add_oclgrind_test(loss_oclgrind loss_test "LossTest.*")
gesturecl_add_oclgrind_test(sequence_oclgrind sequence_test "*T3_B7_F3*")
gesturecl_add_oclgrind_test(reduce_oclgrind reduce_test "Sizes/ReduceSweep.*/2:Reduce.*")
# The six networks whole, at tiny sizes: modes, save/load, init (the finite-difference and
# training tests run hundreds of forwards: 270 s here; their kernels have their own sweeps).
# The paper-size networks are left out: they need more memory than oclgrind's 128 MiB, which the
# build refuses up front (this went unseen while run_oclgrind.sh lost its command's status).
gesturecl_add_oclgrind_test(networks_oclgrind networks_test
    "-*FiftyTraining*:*FiniteDifferences*:Networks.PaperSizes:Networks.PlannedParameterCountIsTheBuiltOne")
gesturecl_add_oclgrind_test(optim_oclgrind optim_test "Optim.SingleSteps*:Optim.ZeroAndClip*:Optim.Adam*")

# docs/commands.md and the README against `gesturecl --help`: every command, flag and
# environment variable documented, no stale flag, every link resolving.
add_test(NAME docs_cover_every_flag
         COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/docs/docs_test.py" $<TARGET_FILE:gesturecl> "${PROJECT_SOURCE_DIR}")
set_tests_properties(docs_cover_every_flag PROPERTIES LABELS "app" TIMEOUT 120)

# The rooms' includes point down the layout's order (docs/developing.md), never back up.
add_test(NAME include_graph_points_down
         COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/docs/include_graph_test.py" "${PROJECT_SOURCE_DIR}")
set_tests_properties(include_graph_points_down PROPERTIES LABELS "app" TIMEOUT 60)

# cmake --install into a moved temporary prefix, then the pipeline from there (the installed
# command finds its configs, joint maps and scripts relative to itself).
add_test(NAME install_and_run_from_prefix
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh" "${PROJECT_BINARY_DIR}")
set_tests_properties(install_and_run_from_prefix PROPERTIES LABELS "app" TIMEOUT 600)

# The command line end to end (init, inspect, their errors).
add_test(NAME cli_checkpoint_commands
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(cli_checkpoint_commands PROPERTIES LABELS "app;networks" TIMEOUT 300)

# `gesturecl generate --stream` end to end: standard input, raw PCM and a slowly fed FIFO give
# the bytes of the offline file; frames leave before the input ends; its refusals.
add_test(NAME cli_generate_stream
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/stream_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(cli_generate_stream PROPERTIES LABELS "app" TIMEOUT 300)

# `gesturecl tune` end to end: the file, devices' line, the commands using it, bad files.
add_test(NAME cli_tune
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/tune_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(cli_tune PROPERTIES LABELS "app;kernels" TIMEOUT 300)

# `gesturecl train` through the command: SIGKILL partway + --resume gives the bits of an
# uninterrupted run; the command's refusals.
add_test(NAME train_resume_after_kill
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/train/resume_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(train_resume_after_kill PROPERTIES LABELS "app;train" TIMEOUT 600)
# Faults injected into the backend (GESTURECL_FAULT): OpenCL calls failing and NaN outputs at N
# spread over a tiny train, generate and conformance --quick (tests/faults/fault_test.sh; its
# second argument, the number of train faults, is 12 here: 60 sweeps further by hand).
add_test(NAME fault_injection
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/faults/fault_test.sh" $<TARGET_FILE:gesturecl> 12)
set_tests_properties(fault_injection PROPERTIES LABELS "app;faults" TIMEOUT 600)
# The kill soak: SIGKILL at random moments and inside file commits, resumed each time, the files
# byte-identical to an uninterrupted run's (12 kills here; the script's default is 30).
add_test(NAME train_kill_soak
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/faults/kill_soak.sh" $<TARGET_FILE:gesturecl> 12)
set_tests_properties(train_kill_soak PROPERTIES LABELS "app;faults" TIMEOUT 600)
# One writer per folder: second writers refused naming the first, stale locks free, readers of a
# running run see complete files only.
add_test(NAME folder_locks
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/faults/folder_lock_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(folder_locks PROPERTIES LABELS "app;faults" TIMEOUT 600)
# A GENEA-layout folder without phase annotations through the command: prepare, train without the
# classifier and the phase discriminator, generate, eval, view.
add_test(NAME train_without_phase_annotations
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/train/unannotated_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(train_without_phase_annotations PROPERTIES LABELS "app;train" TIMEOUT 300)
# `gesturecl render`: the MP4's duration, size, rate and audio stream (ffprobe), and a decoded
# frame showing every joint where the motion puts it (skipped with a message without ffmpeg).
add_test(NAME render_video
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/view/render_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(render_video PROPERTIES LABELS "app" TIMEOUT 300)
# The viewer page in headless Chromium (skipped with a message where Chromium is missing).
add_test(NAME view_page_in_chromium
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/view/view_test.sh" $<TARGET_FILE:gesturecl>)
set_tests_properties(view_page_in_chromium PROPERTIES LABELS "app" TIMEOUT 300)
# Every command with a table of bad inputs, and synth / prepare / init killed at random points:
# exit status, message, and what is left on disk.
add_test(NAME cli_bad_input_and_interruptions
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh" $<TARGET_FILE:gesturecl> 3)
set_tests_properties(cli_bad_input_and_interruptions PROPERTIES LABELS "app" TIMEOUT 600)

# ---- Other drivers and small work-group limits.
# The kernel suites on PoCL with every work-group capped at 8 work-items (llvmpipe allows 32):
# local sizes are fitted to the limit by the backend, so a kernel that assumed its work-group
# shape, or a global range rounded up past an unguarded index, fails here.
set(small_workgroup_filter "-*paper*:*Paper*:*6400*:*projection*")
foreach(t gemm_test lstm_test bilstm_test gru_test minibatch_test dense_test batchnorm_test
          softmax_test loss_test sequence_test reduce_test optim_test dropout_test)
  add_test(NAME ${t}_workgroups_of_8 COMMAND ${t} "--gtest_filter=${small_workgroup_filter}")
  set_tests_properties(${t}_workgroups_of_8 PROPERTIES LABELS "kernels;small_workgroups"
                       ENVIRONMENT "GESTURECL_MAX_WORK_GROUP_SIZE=8" TIMEOUT 600)
endforeach()

# The two register-tile forms of the GEMM and the fused recurrent steps (Context::wide_vectors:
# one pass over 8 x 32 where a register holds 16 floats, passes of 16 columns otherwise): the
# ordinary run takes the machine's form, these take each form whatever the machine (an AVX2
# machine builds the wide one too, in emulated vectors), on the same shapes as above.
foreach(t gemm_test lstm_test bilstm_test gru_test)
  foreach(form wide passes)
    add_test(NAME ${t}_tile_${form} COMMAND ${t} "--gtest_filter=${small_workgroup_filter}")
    set_tests_properties(${t}_tile_${form} PROPERTIES LABELS "kernels;register_tiles"
                         ENVIRONMENT "GESTURECL_REGISTER_TILE=${form}" TIMEOUT 600)
  endforeach()
endforeach()

# The two kernel families (Context::kernel_family: the CPU shape of kernels/gemm.cl, and
# the SIMT shape of kernels/gemm_simt.cl, work-groups staging tiles in local memory), each forced
# whatever this driver would pick, on the same shapes; the SIMT one also with work-groups capped
# at 8 (where it takes smaller tiles), and under the layers built on the GEMM.
foreach(family cpu simt)
  add_test(NAME gemm_test_family_${family} COMMAND gemm_test "--gtest_filter=${small_workgroup_filter}")
  set_tests_properties(gemm_test_family_${family} PROPERTIES LABELS "kernels;families"
                       ENVIRONMENT "GESTURECL_KERNEL_FAMILY=${family}" TIMEOUT 600)
endforeach()
add_test(NAME gemm_test_family_simt_workgroups_of_8 COMMAND gemm_test "--gtest_filter=${small_workgroup_filter}")
set_tests_properties(gemm_test_family_simt_workgroups_of_8 PROPERTIES LABELS "kernels;families;small_workgroups"
                     ENVIRONMENT "GESTURECL_KERNEL_FAMILY=simt;GESTURECL_MAX_WORK_GROUP_SIZE=8" TIMEOUT 600)
foreach(t lstm_test bilstm_test gru_test dense_test minibatch_test batchnorm_test)
  add_test(NAME ${t}_family_simt COMMAND ${t} "--gtest_filter=${small_workgroup_filter}")
  set_tests_properties(${t}_family_simt PROPERTIES LABELS "kernels;families"
                       ENVIRONMENT "GESTURECL_KERNEL_FAMILY=simt" TIMEOUT 600)
endforeach()

# The llvmpipe loop limit's reproducer (tests/drivers/README.md): it passes on PoCL, and on
# rusticl it is expected to show the bug; that test fails once a Mesa release fixes it.
add_executable(llvmpipe_loop_limit drivers/llvmpipe_loop_limit.c)
set_source_files_properties(drivers/llvmpipe_loop_limit.c PROPERTIES LANGUAGE CXX)
target_link_libraries(llvmpipe_loop_limit PRIVATE OpenCL::OpenCL OpenCL::Headers)
# Every program the host builds compiles with clang -Wall -Wextra and no warning, both tile
# forms, with and without fp64, fma and native prefetch (skipped without clang).
add_test(NAME kernels_compile_without_warnings
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/drivers/kernel_warnings_test.sh" "${PROJECT_SOURCE_DIR}/kernels")
set_tests_properties(kernels_compile_without_warnings PROPERTIES LABELS "kernels" TIMEOUT 120)
add_test(NAME llvmpipe_loop_limit_reproducer_on_pocl
         COMMAND llvmpipe_loop_limit "Portable Computing Language")
set_tests_properties(llvmpipe_loop_limit_reproducer_on_pocl PROPERTIES LABELS "backend" TIMEOUT 120)

# Mesa's rusticl on llvmpipe through a private vendors folder (tests/drivers/run_rusticl.sh;
# skipped where mesa-opencl-icd is missing): the conformance command's quick run and the
# kernel suites, whole but for the recurrent layers' B 64 paper shapes (llvmpipe runs our
# CPU-tuned kernels 30-100 times slower than PoCL: the LSTM suite took 113 s whole, 59 s
# without them; the B 32 paper shapes stay).
set(rusticl "${CMAKE_CURRENT_SOURCE_DIR}/drivers/run_rusticl.sh")
add_test(NAME rusticl_conformance_quick COMMAND "${rusticl}" $<TARGET_FILE:gesturecl> conformance --quick --no-peer)
add_test(NAME rusticl_loop_limit_bug COMMAND "${rusticl}" $<TARGET_FILE:llvmpipe_loop_limit> rusticl)
set_tests_properties(rusticl_loop_limit_bug PROPERTIES WILL_FAIL TRUE)
set(rusticl_tests rusticl_conformance_quick rusticl_loop_limit_bug)
foreach(spec "backend_test|*" "gemm_test|*" "dense_test|*" "softmax_test|*" "loss_test|*"
             "sequence_test|*" "reduce_test|*" "optim_test|*" "batchnorm_test|*" "dropout_test|*"
             "minibatch_test|*" "lstm_test|-*_B64_I256_*:LstmWidest.*" "gru_test|-*_B64_I256_*"
             "bilstm_test|-*_B64_I256_*")
  string(REPLACE "|" ";" parts "${spec}")
  list(GET parts 0 binary)
  list(GET parts 1 filter)
  add_test(NAME rusticl_${binary} COMMAND "${rusticl}" $<TARGET_FILE:${binary}> "--gtest_filter=${filter}")
  list(APPEND rusticl_tests rusticl_${binary})
endforeach()
# The widest LSTM a config allows (H 4096), where the fused backward step of the passes form
# would loop past llvmpipe's budget (Lstm::backward_step_fits): its own entry, so that it runs
# beside the LSTM suite (31 s with a cold Mesa cache).
add_test(NAME rusticl_lstm_widest COMMAND "${rusticl}" $<TARGET_FILE:lstm_test> "--gtest_filter=LstmWidest.*")
list(APPEND rusticl_tests rusticl_lstm_widest)
# rusticl_gemm_test takes the family llvmpipe gets (SIMT, Context::kernel_family); the CPU
# shape there too, forced.
add_test(NAME rusticl_gemm_test_family_cpu COMMAND "${rusticl}" $<TARGET_FILE:gemm_test> "--gtest_filter=*")
set_tests_properties(rusticl_gemm_test_family_cpu PROPERTIES ENVIRONMENT "GESTURECL_KERNEL_FAMILY=cpu")
list(APPEND rusticl_tests rusticl_gemm_test_family_cpu)
# llvmpipe compiles each kernel variant at its first launch and caches it (Mesa's shader cache).
# The conformance run needs the kernels of the suites, so it waits for them and finds them in
# the cache. With a cold cache the label took 136 s on the 2-core AVX2 machine (2026-12-22), since
# the kernels' multiply-adds are mad() there (Context, GESTURECL_FMA); with fma(), which llvmpipe
# emulates, its tests on the former reduced shapes took 29 minutes in all (rusticl_gru_test
# alone 677 s).
set(rusticl_kernel_suites ${rusticl_tests})
list(REMOVE_ITEM rusticl_kernel_suites rusticl_conformance_quick rusticl_loop_limit_bug)
set_tests_properties(rusticl_conformance_quick PROPERTIES DEPENDS "${rusticl_kernel_suites}")
set_tests_properties(${rusticl_tests} PROPERTIES LABELS "rusticl" SKIP_RETURN_CODE 77 TIMEOUT 600)

# `gesturecl bench --json`: the file, its context block and counters.
if(GESTURECL_BUILD_BENCH)
  add_test(NAME bench_json_output
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_json_test.sh" $<TARGET_FILE:gesturecl>)
  set_tests_properties(bench_json_output PROPERTIES LABELS "app;bench" TIMEOUT 300)
endif()
# The ratio verdict of scripts/bench_compare.py on hand-made result files.
add_test(NAME bench_compare_verdicts COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_compare_test.py")
set_tests_properties(bench_compare_verdicts PROPERTIES LABELS "bench" TIMEOUT 120)

# Data-parallel training under MPI (label mpi; tests/mpi/): two ranks on this machine's loopback.
find_program(MPIRUN_EXECUTABLE mpirun)
if(MPI_CXX_FOUND AND MPIRUN_EXECUTABLE)
  add_executable(data_parallel_test mpi/data_parallel_test.cpp)
  target_compile_features(data_parallel_test PRIVATE cxx_std_17)
  target_include_directories(data_parallel_test PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(data_parallel_test PRIVATE gesturecl::train gesturecl::warnings)
  add_executable(replicas_test mpi/replicas_test.cpp)
  target_compile_features(replicas_test PRIVATE cxx_std_17)
  target_include_directories(replicas_test PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(replicas_test PRIVATE gesturecl::train gesturecl::warnings)
  add_test(NAME mpi_sums_over_three_ranks_in_ring_order
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_mpi.sh" 3 $<TARGET_FILE:replicas_test>)
  add_test(NAME mpi_steps_of_two_ranks_match_one_process
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_mpi.sh" 2 $<TARGET_FILE:data_parallel_test>)
  add_test(NAME mpi_train_rerun_is_bit_identical
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/mpi/train_mpi_test.sh" rerun $<TARGET_FILE:gesturecl>)
  add_test(NAME mpi_train_kill_one_rank
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/mpi/train_mpi_test.sh" kill $<TARGET_FILE:gesturecl>)
  set_tests_properties(mpi_sums_over_three_ranks_in_ring_order mpi_steps_of_two_ranks_match_one_process mpi_train_rerun_is_bit_identical
                       mpi_train_kill_one_rank PROPERTIES LABELS mpi TIMEOUT 600 RUN_SERIAL TRUE)
else()
  message(STATUS "MPI or mpirun not found: the mpi tests are not registered")
endif()

# The commands read a tuning file and built programs from the user's cache
# (tune/tuning_file.hpp, backend/program_cache.hpp); the tests never do: every test run through
# add_test (and every GoogleTest case, gesturecl_add_test) gets a cache folder of the build's
# own, which no tune writes into (the tests that tune set their own), so a developer's tuning
# cannot change them; the programs the tests build are shared there.
get_property(gesturecl_script_tests DIRECTORY PROPERTY TESTS)
foreach(t IN LISTS gesturecl_script_tests)
  set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT "GESTURECL_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/test-cache")
endforeach()
