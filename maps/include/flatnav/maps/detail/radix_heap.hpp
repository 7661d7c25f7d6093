#pragma once
// A monotone priority queue of integer keys (a radix heap: Ahuja, Mehlhorn, Orlin and Tarjan
// 1990): for searches whose popped keys never decrease, as A*'s f with a consistent heuristic.
// Pushing and popping cost a few operations each, where a binary heap of thousands of entries
// walks a dozen levels of memory.

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace flatnav::detail {

/// Items with a key; pop() gives one of least key. A key below the last one popped (an inconsistent
/// heuristic's dip) waits in a binary heap of its own that is emptied first, so the order stays a
/// priority queue's. Buckets keep their storage when cleared, so a search of a size seen before
/// does not allocate.
template <typename Item>
class RadixHeap {
 public:
  void push(std::uint64_t key, const Item& item) {
    ++size_;
    if (key < last_) {
      below_.push_back({key, item});
      std::push_heap(below_.begin(), below_.end(), later);
      return;
    }
    buckets_[bucket_of(key)].push_back({key, item});
  }
  /// Precondition: not empty.
  Item pop() {
    if (!below_.empty()) {
      std::pop_heap(below_.begin(), below_.end(), later);
      const Item item = below_.back().item;
      below_.pop_back();
      --size_;
      return item;
    }
    if (buckets_[0].empty()) refill();
    const Item item = buckets_[0].back().item;
    buckets_[0].pop_back();
    --size_;
    return item;
  }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] std::size_t size() const { return size_; }
  void clear() {
    for (auto& bucket : buckets_) bucket.clear();
    below_.clear();
    size_ = 0, last_ = 0;
  }
  /// Gives every item a new key (the search's focus moved): key_of(item) -> key.
  template <typename KeyOf>
  void rekey(KeyOf&& key_of) {
    scratch_.clear();
    for (const Entry& e : below_) scratch_.push_back({key_of(e.item), e.item});
    below_.clear();
    for (auto& bucket : buckets_) {
      for (const Entry& e : bucket) scratch_.push_back({key_of(e.item), e.item});
      bucket.clear();
    }
    std::uint64_t least = ~std::uint64_t{0};
    for (const Entry& e : scratch_) least = std::min(least, e.key);
    last_ = scratch_.empty() ? 0 : least;
    for (const Entry& e : scratch_) buckets_[bucket_of(e.key)].push_back(e);
  }

 private:
  struct Entry {
    std::uint64_t key;
    Item item;
  };
  static bool later(const Entry& a, const Entry& b) { return a.key > b.key; }  // a min-heap by key
  [[nodiscard]] int bucket_of(std::uint64_t key) const { return key == last_ ? 0 : 64 - __builtin_clzll(key ^ last_); }
  /// Bucket 0 is empty: the least key of the first non-empty bucket becomes the last, and that
  /// bucket's items move to lower buckets (each item moves down at most 64 times in all).
  void refill() {
    int i = 1;
    while (buckets_[i].empty()) ++i;
    std::vector<Entry>& from = buckets_[i];
    std::uint64_t least = from.front().key;
    for (const Entry& e : from) least = std::min(least, e.key);
    last_ = least;
    for (const Entry& e : from) buckets_[bucket_of(e.key)].push_back(e);
    from.clear();
  }

  std::array<std::vector<Entry>, 65> buckets_;
  std::vector<Entry> below_;  // keys below last_, a min-heap
  std::vector<Entry> scratch_;
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
};

}  // namespace flatnav::detail
