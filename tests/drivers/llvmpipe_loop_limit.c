/* Minimal reproducer: Mesa's llvmpipe (through rusticl) ends a work-item's loops after 65,535
 * iterations in all, silently, so a kernel computes a wrong result instead of taking long.
 *
 * Build:  cc -O2 -o llvmpipe_loop_limit llvmpipe_loop_limit.c -lOpenCL
 * Run:    RUSTICL_ENABLE=llvmpipe ./llvmpipe_loop_limit rusticl     (expected: exit 1, the bug)
 *         ./llvmpipe_loop_limit "Portable Computing Language"       (expected: exit 0)
 * The argument is a part of the platform name to run on (first platform when omitted).
 *
 * Each case runs one work-item that counts its loop iterations; every count should equal the
 * iterations asked for. Exit 0 when all are right, 1 when any is wrong, 2 on setup errors.
 */
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#include <stdio.h>
#include <string.h>

static const char* kSource =
    "__kernel void single_loop(__global int* out, const int n) {\n"
    "  int count = 0;\n"
    "  for (int i = 0; i < n; ++i) count += 1;\n"
    "  out[0] = count;\n"
    "}\n"
    "__kernel void nested_loops(__global int* out, const int outer, const int inner) {\n"
    "  int count = 0;\n"
    "  for (int i = 0; i < outer; ++i)\n"
    "    for (int j = 0; j < inner; ++j) count += 1;\n"
    "  out[0] = count;\n"
    "}\n";

#define CHECK(call, what)                                              \
  do {                                                                 \
    cl_int e_ = (call);                                                \
    if (e_ != CL_SUCCESS) {                                            \
      fprintf(stderr, "%s failed: OpenCL error %d\n", what, (int)e_); \
      return 2;                                                        \
    }                                                                  \
  } while (0)

int main(int argc, char** argv) {
  const char* want = argc > 1 ? argv[1] : "";
  cl_platform_id platforms[16];
  cl_uint count = 0;
  CHECK(clGetPlatformIDs(16, platforms, &count), "clGetPlatformIDs");
  cl_platform_id platform = NULL;
  char name[256] = "", version[256] = "";
  for (cl_uint p = 0; p < count && platform == NULL; ++p) {
    clGetPlatformInfo(platforms[p], CL_PLATFORM_NAME, sizeof name, name, NULL);
    cl_uint devices = 0;
    if (strstr(name, want) != NULL &&
        clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, 0, NULL, &devices) == CL_SUCCESS && devices > 0) {
      platform = platforms[p];
    }
  }
  if (platform == NULL) {
    fprintf(stderr, "no platform with a device matches '%s'\n", want);
    return 2;
  }
  cl_device_id device;
  CHECK(clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 1, &device, NULL), "clGetDeviceIDs");
  char device_name[256] = "";
  clGetDeviceInfo(device, CL_DEVICE_NAME, sizeof device_name, device_name, NULL);
  clGetDeviceInfo(device, CL_DRIVER_VERSION, sizeof version, version, NULL);
  printf("platform %s, device %s, driver %s\n", name, device_name, version);

  cl_int err;
  cl_context ctx = clCreateContext(NULL, 1, &device, NULL, NULL, &err);
  CHECK(err, "clCreateContext");
  cl_command_queue queue = clCreateCommandQueue(ctx, device, 0, &err);
  CHECK(err, "clCreateCommandQueue");
  cl_program program = clCreateProgramWithSource(ctx, 1, &kSource, NULL, &err);
  CHECK(err, "clCreateProgramWithSource");
  CHECK(clBuildProgram(program, 1, &device, "", NULL, NULL), "clBuildProgram");
  cl_mem out = clCreateBuffer(ctx, CL_MEM_READ_WRITE, sizeof(cl_int), NULL, &err);
  CHECK(err, "clCreateBuffer");
  cl_kernel single = clCreateKernel(program, "single_loop", &err);
  CHECK(err, "clCreateKernel single_loop");
  cl_kernel nested = clCreateKernel(program, "nested_loops", &err);
  CHECK(err, "clCreateKernel nested_loops");

  int wrong = 0;
  const size_t one = 1;
  const cl_int singles[] = {1000, 65534, 65535, 65536, 100000};
  for (size_t c = 0; c < sizeof singles / sizeof singles[0]; ++c) {
    cl_int n = singles[c], got = -1;
    CHECK(clSetKernelArg(single, 0, sizeof out, &out), "clSetKernelArg");
    CHECK(clSetKernelArg(single, 1, sizeof n, &n), "clSetKernelArg");
    CHECK(clEnqueueNDRangeKernel(queue, single, 1, NULL, &one, &one, 0, NULL, NULL), "clEnqueueNDRangeKernel");
    CHECK(clEnqueueReadBuffer(queue, out, CL_TRUE, 0, sizeof got, &got, 0, NULL, NULL), "clEnqueueReadBuffer");
    printf("single loop of %6d iterations: counted %6d%s\n", n, got, got == n ? "" : "  WRONG");
    wrong += got != n;
  }
  const cl_int nests[][2] = {{100, 100}, {256, 256}, {300, 257}};
  for (size_t c = 0; c < sizeof nests / sizeof nests[0]; ++c) {
    cl_int outer = nests[c][0], inner = nests[c][1], got = -1;
    CHECK(clSetKernelArg(nested, 0, sizeof out, &out), "clSetKernelArg");
    CHECK(clSetKernelArg(nested, 1, sizeof outer, &outer), "clSetKernelArg");
    CHECK(clSetKernelArg(nested, 2, sizeof inner, &inner), "clSetKernelArg");
    CHECK(clEnqueueNDRangeKernel(queue, nested, 1, NULL, &one, &one, 0, NULL, NULL), "clEnqueueNDRangeKernel");
    CHECK(clEnqueueReadBuffer(queue, out, CL_TRUE, 0, sizeof got, &got, 0, NULL, NULL), "clEnqueueReadBuffer");
    printf("nested loops %d x %d: counted %6d of %6d%s\n", outer, inner, got, outer * inner,
           got == outer * inner ? "" : "  WRONG");
    wrong += got != outer * inner;
  }
  printf("%s\n", wrong ? "the driver ended loops early (the bug)" : "every loop ran to its end");
  return wrong ? 1 : 0;
}
