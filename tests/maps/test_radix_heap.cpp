#include <gtest/gtest.h>

#include <algorithm>
#include <queue>
#include <random>
#include <vector>

#include "flatnav/maps/detail/radix_heap.hpp"

namespace flatnav {
namespace {

using detail::RadixHeap;
using Reference = std::priority_queue<std::uint64_t, std::vector<std::uint64_t>, std::greater<>>;

TEST(RadixHeap, PopsKeysInOrderAsASearchPushesThem) {
  // As Dijkstra pushes: each key at least the last popped, by a random step.
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<std::uint64_t> step(0, 5000);
  RadixHeap<std::uint64_t> heap;
  Reference reference;
  std::uint64_t last = 0;
  for (int round = 0; round < 20000; ++round) {
    for (int i = 0; i < 3; ++i) {
      const std::uint64_t key = last + step(rng);
      heap.push(key, key), reference.push(key);
    }
    const std::uint64_t popped = heap.pop();
    ASSERT_EQ(popped, reference.top());
    reference.pop();
    last = popped;
  }
  while (!heap.empty()) {
    ASSERT_EQ(heap.pop(), reference.top());
    reference.pop();
  }
  EXPECT_TRUE(reference.empty());
}

TEST(RadixHeap, AKeyBelowTheLastPoppedComesFirstAndInOrder) {
  RadixHeap<std::uint64_t> heap;
  for (std::uint64_t key : {100u, 200u, 300u}) heap.push(key, key);
  EXPECT_EQ(heap.pop(), 100u);
  heap.push(50, 50), heap.push(20, 20), heap.push(150, 150);  // two dips below 100
  EXPECT_EQ(heap.pop(), 20u);
  EXPECT_EQ(heap.pop(), 50u);
  EXPECT_EQ(heap.pop(), 150u);
  EXPECT_EQ(heap.pop(), 200u);
  EXPECT_EQ(heap.pop(), 300u);
  EXPECT_TRUE(heap.empty());
}

TEST(RadixHeap, RekeyedItemsComeOutByTheirNewKeys) {
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> value(0, 1'000'000);
  RadixHeap<int> heap;
  std::vector<int> items;
  for (int i = 0; i < 500; ++i) items.push_back(value(rng)), heap.push(std::uint64_t(items.back()), items.back());
  for (int i = 0; i < 100; ++i) static_cast<void>(heap.pop());  // the smallest hundred are gone
  std::sort(items.begin(), items.end());
  items.erase(items.begin(), items.begin() + 100);
  // New keys reverse the order: the largest item first.
  heap.rekey([](int item) { return std::uint64_t(2'000'000 - item); });
  for (auto it = items.rbegin(); it != items.rend(); ++it) ASSERT_EQ(heap.pop(), *it);
  EXPECT_TRUE(heap.empty());
  heap.push(7, 7);
  EXPECT_EQ(heap.size(), 1u);
  heap.clear();
  EXPECT_TRUE(heap.empty());
}

}  // namespace
}  // namespace flatnav
