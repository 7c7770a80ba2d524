#pragma once
// Image planes: a view type over rows with a stride, and aligned storage that owns them.
//
// The hot path takes views and writes into caller-owned planes, so nothing is allocated per
// cycle (CONVENTIONS "Images"). A plane's rows start on kRowAlignment-byte boundaries; the
// stride is in *bytes* (as OpenCV's Mat::step) and is at least width * sizeof(T). Kernels must
// not assume stride == width: views over caller memory (a cv::Mat, a video frame) are allowed.
//
//     Plane<std::uint8_t> img(257, 131);          // allocates once
//     ImageView<std::uint8_t> v = img.view();     // cheap, non-owning
//     v.row(3)[256] = 42;
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <type_traits>

namespace trackgrasp::core {

inline constexpr std::size_t kRowAlignment = 64;  // one cache line / one AVX-512 vector

template <typename T>
struct ImageView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride_bytes = 0;

  T* row(int y) const {
    using Byte = std::conditional_t<std::is_const_v<T>, const std::byte, std::byte>;
    return reinterpret_cast<T*>(reinterpret_cast<Byte*>(data) + y * stride_bytes);
  }
  T& at(int x, int y) const { return row(y)[x]; }
  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
  /// Implicit view-to-const conversion, as T* converts to const T*.
  operator ImageView<const T>() const { return {data, width, height, stride_bytes}; }
};

template <typename T>
using ConstImageView = ImageView<const T>;

namespace detail {
struct AlignedFree {
  void operator()(void* p) const { std::free(p); }
};
}  // namespace detail

/// Owning, aligned 2-D storage. Movable, not copyable (copies of frames are never implicit).
template <typename T>
class Plane {
 public:
  Plane() = default;
  Plane(int width, int height) { reset(width, height); }
  Plane(Plane&&) noexcept = default;
  Plane& operator=(Plane&&) noexcept = default;

  /// (Re)allocates for width x height, zero-filled. The only allocating call.
  void reset(int width, int height) {
    width_ = width;
    height_ = height;
    const std::size_t row_bytes = static_cast<std::size_t>(width) * sizeof(T);
    stride_ = ((row_bytes + kRowAlignment - 1) / kRowAlignment) * kRowAlignment;
    if (stride_ == 0) stride_ = kRowAlignment;
    // One spare aligned row-chunk at the end so a full-vector read at the last row's end stays
    // inside the allocation.
    const std::size_t bytes =
        stride_ * static_cast<std::size_t>(height > 0 ? height : 0) + kRowAlignment;
    storage_.reset(static_cast<std::byte*>(std::aligned_alloc(kRowAlignment, bytes)));
    if (!storage_) throw std::bad_alloc();
    for (std::size_t i = 0; i < bytes; ++i) storage_.get()[i] = std::byte{0};
  }

  int width() const { return width_; }
  int height() const { return height_; }
  std::ptrdiff_t stride_bytes() const { return static_cast<std::ptrdiff_t>(stride_); }
  T* row(int y) { return view().row(y); }
  const T* row(int y) const { return cview().row(y); }

  ImageView<T> view() {
    return {reinterpret_cast<T*>(storage_.get()), width_, height_, stride_bytes()};
  }
  ConstImageView<T> view() const { return cview(); }
  ConstImageView<T> cview() const {
    return {reinterpret_cast<const T*>(storage_.get()), width_, height_, stride_bytes()};
  }

 private:
  std::unique_ptr<std::byte, detail::AlignedFree> storage_;
  int width_ = 0;
  int height_ = 0;
  std::size_t stride_ = 0;
};

/// Copies the pixels (not the padding) of `src` into `dst`; sizes must match.
template <typename T>
void copy_pixels(ConstImageView<T> src, ImageView<T> dst) {
  for (int y = 0; y < src.height; ++y) {
    const T* s = src.row(y);
    T* d = dst.row(y);
    for (int x = 0; x < src.width; ++x) d[x] = s[x];
  }
}

/// True when both views have the same size and equal pixels (padding ignored).
template <typename T>
bool equal_pixels(ConstImageView<T> a, ConstImageView<T> b) {
  if (a.width != b.width || a.height != b.height) return false;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      if (a.row(y)[x] != b.row(y)[x]) return false;
  return true;
}

}  // namespace trackgrasp::core
