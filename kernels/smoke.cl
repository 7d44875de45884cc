// smoke.cl: the smallest useful kernel, y = a * x + y, used by `gesturecl smoke` and the backend
// tests to prove that a device compiles and runs OpenCL C 1.2 and returns the right numbers.

__kernel void smoke_axpy(const int n, const float a, __global const float* x,
                         __global float* y) {
  const int i = get_global_id(0);
  if (i < n) y[i] = a * x[i] + y[i];
}
