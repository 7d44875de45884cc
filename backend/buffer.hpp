// A typed device buffer of `count` elements of T, owned (RAII through cl::Buffer) and bound to
// the Context whose queue moves data. Transfers are blocking, so a host vector may be reused as
// soon as upload() returns and holds the data as soon as download() returns.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "backend/context.hpp"
#include "backend/error.hpp"

namespace gesturecl {

// A number no buffer write has had before (Buffer::version): process-wide, so that a buffer
// that replaces another never repeats a version a cache saw.
inline std::uint64_t next_buffer_version() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}

template <typename T>
class Buffer {
  static_assert(std::is_trivially_copyable_v<T>, "device buffers hold plain values");

 public:
  Buffer() = default;
  // A new buffer holds zeros: every byte a kernel can read has been written. Kernels never rely
  // on it, but compilers may merge "if (accumulate) y += v; else y = v;" into a load of y under
  // a select, which oclgrind reports as a read of uninitialised memory; zeroing also makes the
  // contents of a buffer deterministic from the start.
  // The zeros are written from a host block of at most 1 MiB, reused: a large buffer costs no
  // host copy of its size.
  Buffer(Context& ctx, std::size_t count, cl_mem_flags flags = CL_MEM_READ_WRITE) : ctx_(&ctx), count_(count) {
    allocate(flags);
    const std::vector<T> zeros(std::min<std::size_t>(count_, std::max<std::size_t>(1, (1u << 20) / sizeof(T))), T{});
    for (std::size_t at = 0; at < count_; at += zeros.size()) upload(zeros.data(), std::min(zeros.size(), count_ - at), at);
  }
  Buffer(Context& ctx, const std::vector<T>& values, cl_mem_flags flags = CL_MEM_READ_WRITE)
      : ctx_(&ctx), count_(values.size()) {
    allocate(flags);
    upload(values);
  }

  // A view of `count` elements of parent starting at element `offset` (clCreateSubBuffer). The
  // byte offset must be a multiple of the device's CL_DEVICE_MEM_BASE_ADDR_ALIGN.
  static Buffer sub_buffer(const Buffer& parent, std::size_t offset, std::size_t count) {
    parent.check_range(count, offset, "sub_buffer");
    if (count == 0) throw BackendError("a sub-buffer needs at least one element");
    const cl_buffer_region region{offset * sizeof(T), count * sizeof(T)};
    cl_int err = CL_SUCCESS;
    Buffer view;
    view.ctx_ = parent.ctx_;
    view.count_ = count;
    cl::Buffer whole = parent.buffer_;  // a second reference: createSubBuffer is not const
    view.buffer_ = whole.createSubBuffer(CL_MEM_READ_WRITE, CL_BUFFER_CREATE_TYPE_REGION, &region,
                                         &err);
    cl_check(err, "clCreateSubBuffer", std::to_string(region.origin) + " bytes in");
    return view;
  }

  // Changes with every write made through this Buffer object: upload() and fill() set it, and
  // code that writes the buffer with a kernel calls mark_written() (the optimizers, for the
  // parameters' values). Layers key layouts they derive from a weight on it (nn::WeightLayout),
  // so that a weight that has not been written since is not laid out again. A sub-buffer view
  // or a copy of this object shares its memory but has a version of its own.
  std::uint64_t version() const { return version_; }
  void mark_written() { version_ = next_buffer_version(); }

  std::size_t size() const { return count_; }
  std::size_t bytes() const { return count_ * sizeof(T); }
  bool empty() const { return count_ == 0; }
  const cl::Buffer& cl() const { return buffer_; }
  Context& context() const { return *ctx_; }

  // Writes count values at element offset `offset`.
  void upload(const T* values, std::size_t count, std::size_t offset = 0) {
    check_range(count, offset, "upload");
    mark_written();
    ctx_->count_host_wait();
    cl_check(ctx_->queue().enqueueWriteBuffer(buffer_, CL_TRUE, offset * sizeof(T),
                                              count * sizeof(T), values),
             "clEnqueueWriteBuffer");
  }
  void upload(const std::vector<T>& values, std::size_t offset = 0) {
    upload(values.data(), values.size(), offset);
  }

  void download(T* out, std::size_t count, std::size_t offset = 0) const {
    check_range(count, offset, "download");
    ctx_->count_host_wait();
    cl_check(ctx_->queue().enqueueReadBuffer(buffer_, CL_TRUE, offset * sizeof(T),
                                             count * sizeof(T), out),
             "clEnqueueReadBuffer");
  }
  std::vector<T> download() const {
    std::vector<T> out(count_);
    download(out.data(), count_);
    return out;
  }

  // Sets every element to value. A blocking write of a host copy rather than
  // clEnqueueFillBuffer: oclgrind does not count filled memory as initialised, and would report
  // every later read as an uninitialised one. Layers zero large buffers with kernels instead.
  void fill(const T& value) {
    const std::vector<T> values(count_, value);
    upload(values);
  }

 private:
  void check_range(std::size_t count, std::size_t offset, const char* what) const {
    if (ctx_ == nullptr) throw BackendError(std::string(what) + " on an unallocated buffer");
    if (offset + count > count_) {
      throw BackendError(std::string(what) + " of " + std::to_string(count) +
                         " elements at offset " + std::to_string(offset) +
                         " overruns a buffer of " + std::to_string(count_));
    }
  }

  // Checked against the device's limits (Context::reserve) before clCreateBuffer; the element
  // count must fit the kernels' int indices.
  void allocate(cl_mem_flags flags) {
    if (count_ == 0) throw BackendError("a device buffer needs at least one element");
    if (count_ > std::size_t(std::numeric_limits<int>::max())) {
      throw BackendError("a device buffer of " + std::to_string(count_) +
                         " elements is past the 2^31 - 1 that kernels index: the sizes asked for are too large");
    }
    allocation_ = ctx_->reserve(bytes());
    cl_int err = CL_SUCCESS;
    buffer_ = cl::Buffer(ctx_->cl_context(), flags, bytes(), nullptr, &err);
    cl_check(err, "clCreateBuffer", std::to_string(bytes()) + " bytes");
  }

  Context* ctx_ = nullptr;
  std::size_t count_ = 0;
  std::uint64_t version_ = 0;
  cl::Buffer buffer_;
  std::shared_ptr<Context::Allocation> allocation_;  // none for a sub-buffer
};

}  // namespace gesturecl
