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
/// a large array takes one page fault per 2 MiB instead of per 4 KiB. An array of 1 MiB or more is
/// mapped in whole huge pages (its length rounded up to 2 MiB, which also lets the kernel align it):
/// the tail of a partial huge page would otherwise fall back to small pages, and zeroing the rest of
/// a huge page costs far less than the small pages' faults. Smaller arrays stay in small pages.
enum class Pages { kLazy, kPrefaulted, kHuge };

inline constexpr std::size_t kMapBytes = std::size_t{128} << 10;  ///< from here on, fresh pages from mmap
inline constexpr std::size_t kHugeBytes = std::size_t{1} << 20;   ///< from here on, whole huge pages
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

/// The length of the mapping for `bytes` in `pages`: whole huge pages where they are asked for.
constexpr std::size_t mapping_bytes(std::size_t bytes, Pages pages) {
  return pages == Pages::kHuge && bytes >= kHugeBytes ? (bytes + kHugePage - 1) / kHugePage * kHugePage : bytes;
}

/// Fresh anonymous pages, zero, of mapping_bytes(bytes, pages). Throws std::bad_alloc.
inline void* map_fresh_pages(std::size_t bytes, Pages pages) {
  const std::size_t length = mapping_bytes(bytes, pages);
  const int populate = pages == Pages::kPrefaulted ? MAP_POPULATE : 0;
  void* p = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | populate, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  if (length != bytes) madvise(p, length, MADV_HUGEPAGE);  // advice only: ignored where not allowed
  return p;
}

/// A standard allocator whose large blocks are map_fresh_pages(kHuge): for a std::vector of a map's
/// cells, which is filled as soon as it is made. Small blocks come from operator new.
template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>& /*other*/) {}  // NOLINT(google-explicit-constructor)
  [[nodiscard]] T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    return static_cast<T*>(bytes >= kHugeBytes ? map_fresh_pages(bytes, Pages::kHuge) : ::operator new(bytes));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= kHugeBytes)
      munmap(p, mapping_bytes(bytes, Pages::kHuge));
    else
      ::operator delete(p);
  }
  template <typename U>
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator<U>&) {
    return true;
  }
};

template <typename T>
class ZeroedArray {
  static_assert(std::is_trivial_v<T>, "the zeros are the elements' values");

 public:
  ZeroedArray() = default;
  /// n elements, all zero. Throws std::bad_alloc when the memory cannot be had.
  explicit ZeroedArray(std::size_t n, Pages pages = Pages::kLazy) : bytes_(n * sizeof(T)) {
    if (n == 0) return;
    if (bytes_ >= kMapBytes) {
      data_ = static_cast<T*>(map_fresh_pages(bytes_, pages));
      mapped_bytes_ = mapping_bytes(bytes_, pages);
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
    out.data_ = static_cast<T*>(p), out.bytes_ = out.mapped_bytes_ = n * sizeof(T), out.mapped_ = true;
    return out;
  }
  ZeroedArray(ZeroedArray&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)),
        bytes_(other.bytes_),
        mapped_bytes_(other.mapped_bytes_),
        from_allocator_(other.from_allocator_),
        mapped_(other.mapped_) {}
  ZeroedArray& operator=(ZeroedArray&& other) noexcept {
    if (this != &other) {
      release();
      data_ = std::exchange(other.data_, nullptr), bytes_ = other.bytes_, mapped_bytes_ = other.mapped_bytes_;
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
  void release() {
    if (data_ == nullptr) return;
    if (mapped_ || (bytes_ >= kMapBytes && !from_allocator_))
      munmap(data_, mapped_bytes_);
    else
      std::free(data_);
    data_ = nullptr;
  }
  T* data_ = nullptr;
  std::size_t bytes_ = 0;
  std::size_t mapped_bytes_ = 0;  // of the mapping, whole huge pages where they were asked for
  bool from_allocator_ = false;   // malloc'd (a copy) whatever its size
  bool mapped_ = false;           // mapped from a file (map_file) whatever its size
};

}  // namespace flatnav::detail
