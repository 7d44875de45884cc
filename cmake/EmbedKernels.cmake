# gesturecl_embed_kernels(OUTPUT <file.cpp> FILES <a.cl> <b.cl> ...)
#
# Generates a C++ source that holds each kernel file as a byte array (no Python, no raw-string
# delimiter pitfalls) and a table gesturecl::embedded::kernel_files of (name, text). The output is
# regenerated whenever a kernel file changes.
function(gesturecl_embed_kernels)
  cmake_parse_arguments(ARG "" "OUTPUT" "FILES" ${ARGN})
  set(script "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/EmbedKernelsScript.cmake")
  add_custom_command(
    OUTPUT "${ARG_OUTPUT}"
    COMMAND "${CMAKE_COMMAND}" "-DOUTPUT=${ARG_OUTPUT}" "-DFILES=${ARG_FILES}" -P "${script}"
    DEPENDS ${ARG_FILES} "${script}"
    COMMENT "Embedding OpenCL kernel sources"
    VERBATIM)
endfunction()
