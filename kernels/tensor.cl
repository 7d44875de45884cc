// tensor.cl: layout and reduction helpers the layers share.

// x[i] = value for i < n: zeroing gradients and state carries on the device, without a host
// transfer (and, unlike clEnqueueFillBuffer, counted as initialised by oclgrind).
__kernel void fill_value(__global float* x, const int n, const float value) {
  const int i = get_global_id(0);
  if (i < n) x[i] = value;
}

// out (cols, rows) = in (rows, cols)^T, in read at element in_off with row stride ld_in. Used to
// give the GEMMs the layout they read fastest: the weights once per layer call (PyTorch keeps
// W as (out, in)), and the strided operand of a TN product. Work-item (cb, rb) transposes a
// 16 x 16 block: each column of the block is gathered from the 16 rows (which share 16 cache
// lines) into a float16 and written with one vstore16; blocks at the edges go element by
// element. (Sixteen row vloads whose lanes were then shuffled into columns ran as fast on PoCL,
// but oclgrind's uninitialised-value plugin crashed on those 16-lane shuffles; scalar stores
// of each lane cost 20-40 % of the TN and NT products.)
#define TRANSPOSE_COLUMN(c) \
  (float16)(p[0 * ld_in + c], p[1 * ld_in + c], p[2 * ld_in + c], p[3 * ld_in + c], \
            p[4 * ld_in + c], p[5 * ld_in + c], p[6 * ld_in + c], p[7 * ld_in + c], \
            p[8 * ld_in + c], p[9 * ld_in + c], p[10 * ld_in + c], p[11 * ld_in + c], \
            p[12 * ld_in + c], p[13 * ld_in + c], p[14 * ld_in + c], p[15 * ld_in + c])

__kernel void transpose(__global float* out, const int out_off, __global const float* in,
                        const int in_off, const int ld_in, const int rows, const int cols) {
  const int c0 = get_global_id(0) * 16;
  const int r0 = get_global_id(1) * 16;
  if (c0 >= cols || r0 >= rows) return;
  out += out_off;
  in += in_off;
  if (c0 + 16 <= cols && r0 + 16 <= rows) {
    __global const float* p = in + r0 * ld_in + c0;
    vstore16(TRANSPOSE_COLUMN(0), 0, out + (c0 + 0) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(1), 0, out + (c0 + 1) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(2), 0, out + (c0 + 2) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(3), 0, out + (c0 + 3) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(4), 0, out + (c0 + 4) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(5), 0, out + (c0 + 5) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(6), 0, out + (c0 + 6) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(7), 0, out + (c0 + 7) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(8), 0, out + (c0 + 8) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(9), 0, out + (c0 + 9) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(10), 0, out + (c0 + 10) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(11), 0, out + (c0 + 11) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(12), 0, out + (c0 + 12) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(13), 0, out + (c0 + 13) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(14), 0, out + (c0 + 14) * rows + r0);
    vstore16(TRANSPOSE_COLUMN(15), 0, out + (c0 + 15) * rows + r0);
    return;
  }
  const int c_end = min(cols, c0 + 16), r_end = min(rows, r0 + 16);
  for (int r = r0; r < r_end; ++r)
    for (int c = c0; c < c_end; ++c) out[c * rows + r] = in[r * ld_in + c];
}
#undef TRANSPOSE_COLUMN

// out[j] = beta * out[j] + sum_r in[r * cols + j] for j < cols: bias gradients over all T*B
// rows; out2, when not null, gets the same sum (the LSTM's bias_ih and bias_hh gradients are
// equal). Work-item g owns columns 16g .. 16g+15 and adds the rows in order (one float16
// accumulator; a column tail is summed one column at a time), so the result has the same bits
// on every run and device (no atomics, no data-dependent order). When beta == 0, out is not read.
// (One work-item per column, vectorised by PoCL across work-items, read 1 GB/s here; the float16
// form about 10x that.)
inline void sum_rows_store(__global float* out, const int j, const float s, const float beta) {
  if (beta != 0.0f) out[j] = beta * out[j] + s;
  else out[j] = s;
}

__kernel void sum_rows(__global float* out, __global float* out2, __global const float* in,
                       const int rows, const int cols, const float beta) {
  const int j0 = get_global_id(0) * 16;
  if (j0 >= cols) return;
  if (j0 + 16 <= cols) {
    float16 s = 0.0f;
    for (int r = 0; r < rows; ++r) s += vload16(0, in + r * cols + j0);
    const float v[16] = {s.s0, s.s1, s.s2, s.s3, s.s4, s.s5, s.s6, s.s7,
                         s.s8, s.s9, s.sa, s.sb, s.sc, s.sd, s.se, s.sf};
    for (int i = 0; i < 16; ++i) {
      sum_rows_store(out, j0 + i, v[i], beta);
      if (out2) sum_rows_store(out2, j0 + i, v[i], beta);
    }
    return;
  }
  // Columns past the last full sixteen: the same float16 sum with lanes past cols reading
  // column cols-1 again (in bounds, not stored), so one loop over the rows (llvmpipe ends a
  // work-item's loops after 65,535 iterations in all; a loop per tail column, up to 15 x rows,
  // passed that at 4,400 rows: the generator's 63-column output layer at T*B = 6400).
  const int last = cols - 1;
  float16 s = 0.0f;
  for (int r = 0; r < rows; ++r) {
    __global const float* p = in + r * cols;
#define SUM_ROWS_LANE(i) p[min(j0 + i, last)]
    s += (float16)(SUM_ROWS_LANE(0), SUM_ROWS_LANE(1), SUM_ROWS_LANE(2), SUM_ROWS_LANE(3),
                   SUM_ROWS_LANE(4), SUM_ROWS_LANE(5), SUM_ROWS_LANE(6), SUM_ROWS_LANE(7),
                   SUM_ROWS_LANE(8), SUM_ROWS_LANE(9), SUM_ROWS_LANE(10), SUM_ROWS_LANE(11),
                   SUM_ROWS_LANE(12), SUM_ROWS_LANE(13), SUM_ROWS_LANE(14), SUM_ROWS_LANE(15));
#undef SUM_ROWS_LANE
  }
  const float v[16] = {s.s0, s.s1, s.s2, s.s3, s.s4, s.s5, s.s6, s.s7,
                       s.s8, s.s9, s.sa, s.sb, s.sc, s.sd, s.se, s.sf};
  for (int i = 0; i < cols - j0; ++i) {
    sum_rows_store(out, j0 + i, v[i], beta);
    if (out2) sum_rows_store(out2, j0 + i, v[i], beta);
  }
}

// The first pass of sum_rows over many rows (nn::TensorOps::sum_rows): work-item (c, rb) adds
// rows [rb * block, rb * block + block) of columns [256c, 256c + 256), in order, into row rb of
// ws (blocks, cols); sum_rows then adds the blocks' rows in order. A row of the chunk is 1 KiB
// of consecutive memory, which the caches prefetch; sixteen columns of every row, 4 KiB apart
// (sum_rows alone), ran at about 11 GB/s, a fifth of smoke_axpy's. Columns past the last whole
// chunk are summed one at a time.
__kernel void sum_row_blocks(__global float* ws, __global const float* in, const int rows,
                             const int cols, const int block) {
  const int j0 = get_global_id(0) * 256;
  const int rb = get_global_id(1);
  const int r_begin = rb * block, r_end = min(rows, r_begin + block);
  if (j0 >= cols || r_begin >= rows) return;
  ws += rb * cols;
  if (j0 + 256 <= cols) {
    float16 acc[16];
    for (int i = 0; i < 16; ++i) acc[i] = 0.0f;
    for (int r = r_begin; r < r_end; ++r) {
      __global const float* p = in + r * cols + j0;
      for (int i = 0; i < 16; ++i) acc[i] += vload16(i, p);
    }
    for (int i = 0; i < 16; ++i) vstore16(acc[i], i, ws + j0);
    return;
  }
  for (int j = j0; j < cols; ++j) {
    float s = 0.0f;
    for (int r = r_begin; r < r_end; ++r) s += in[r * cols + j];
    ws[j] = s;
  }
}

// Copies a (rows, cols) block: out[r * ld_out + out_off + c] = in[r * ld_in + in_off + c]
// (+= when accumulate != 0). Concatenation along features and its backward.
__kernel void copy_block(__global float* out, const int out_off, const int ld_out,
                         __global const float* in, const int in_off, const int ld_in,
                         const int rows, const int cols, const int accumulate) {
  const int c = get_global_id(0);
  const int r = get_global_id(1);
  if (c >= cols || r >= rows) return;
  const float v = in[r * ld_in + in_off + c];
  __global float* o = out + r * ld_out + out_off + c;
  if (accumulate) *o += v;  // out is not read when not accumulating
  else *o = v;
}
