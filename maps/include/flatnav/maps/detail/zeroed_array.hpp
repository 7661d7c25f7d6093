#pragma once
// An array of zeros (or of a file's bytes, map_file). Large ones are fresh anonymous pages from the kernel (mmap),
// small ones calloc (calloc alone does not promise fresh pages: once glibc's mmap threshold has risen, a large calloc
// reuses heap memory and clears all of it first). Lazy pages cost nothing until they are touched,
// then a page fault each; prefaulted ones are all mapped at once, here, so that later use of the
// array takes none (a workspace built once and used in time-budgeted queries).

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

namespace flatnav::detail {

/// kHuge: lazy, in transparent huge pages where the kernel allows them (madvise), so that touching
/// a large array takes one page fault per 2 MiB instead of per 4 KiB. Arrays under 8 MiB stay in
/// small pages: zeroing a whole huge page for a part of one costs more than the faults it saves.
enum class Pages { kLazy, kPrefaulted, kHuge };

template <typename T>
class ZeroedArray {
  static_assert(std::is_trivial_v<T>, "the zeros are the elements' values");

 public:
  ZeroedArray() = default;
  /// n elements, all zero. Throws std::bad_alloc when the memory cannot be had.
  explicit ZeroedArray(std::size_t n, Pages pages = Pages::kLazy) : bytes_(n * sizeof(T)) {
    if (n == 0) return;
    if (bytes_ >= kMapBytes) {
      const int populate = pages == Pages::kPrefaulted ? MAP_POPULATE : 0;
      void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | populate, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      if (pages == Pages::kHuge && bytes_ >= kHugeBytes)
        madvise(p, bytes_, MADV_HUGEPAGE);  // advice only: ignored where not allowed
      data_ = static_cast<T*>(p);
    } else {
      data_ = static_cast<T*>(std::calloc(n, sizeof(T)));
      if (data_ == nullptr) throw std::bad_alloc();
    }
  }
  /// n elements mapped from an open file at a page-aligned offset, private (writes stay in this
  /// process) and lazy: a page is read when first touched. Throws std::bad_alloc when it cannot be mapped.
  [[nodiscard]] static ZeroedArray map_file(int fd, std::size_t offset, std::size_t n) {
    ZeroedArray out;
    if (n == 0) return out;
    void* p = mmap(nullptr, n * sizeof(T), PROT_READ | PROT_WRITE, MAP_PRIVATE, fd, static_cast<off_t>(offset));
    if (p == MAP_FAILED) throw std::bad_alloc();
    out.data_ = static_cast<T*>(p), out.bytes_ = n * sizeof(T), out.mapped_ = true;
    return out;
  }
  ZeroedArray(ZeroedArray&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)),
        bytes_(other.bytes_),
        from_allocator_(other.from_allocator_),
        mapped_(other.mapped_) {}
  ZeroedArray& operator=(ZeroedArray&& other) noexcept {
    if (this != &other) {
      release();
      data_ = std::exchange(other.data_, nullptr), bytes_ = other.bytes_;
      from_allocator_ = other.from_allocator_, mapped_ = other.mapped_;
    }
    return *this;
  }
  ZeroedArray(const ZeroedArray&) = delete;
  ZeroedArray& operator=(const ZeroedArray&) = delete;
  ~ZeroedArray() { release(); }
  /// An equal array (copies are explicit: arrays here are large). Its memory comes from the
  /// allocator, not fresh pages (it is all written here): a process that keeps what it frees mapped
  /// reuses pages for it instead of faulting in new ones.
  [[nodiscard]] ZeroedArray copy() const {
    ZeroedArray out;
    if (bytes_ == 0) return out;
    out.data_ = static_cast<T*>(std::malloc(bytes_));
    if (out.data_ == nullptr) throw std::bad_alloc();
    out.bytes_ = bytes_, out.from_allocator_ = true;
    std::memcpy(out.data_, data_, bytes_);
    return out;
  }

  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  [[nodiscard]] std::size_t size() const { return bytes_ / sizeof(T); }
  [[nodiscard]] T* data() { return data_; }
  [[nodiscard]] const T* data() const { return data_; }

 private:
  static constexpr std::size_t kMapBytes = std::size_t{128} << 10;
  static constexpr std::size_t kHugeBytes = std::size_t{8} << 20;
  void release() {
    if (data_ == nullptr) return;
    if (mapped_ || (bytes_ >= kMapBytes && !from_allocator_))
      munmap(data_, bytes_);
    else
      std::free(data_);
    data_ = nullptr;
  }
  T* data_ = nullptr;
  std::size_t bytes_ = 0;
  bool from_allocator_ = false;  // malloc'd (a copy) whatever its size
  bool mapped_ = false;          // mapped from a file (map_file) whatever its size
};

}  // namespace flatnav::detail
