#include "core/util/small_vector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace skeltrack {
namespace {

struct Pair {
  int a = -1;
  int b = -1;
  friend bool operator==(const Pair&, const Pair&) = default;
};

using List = SmallVector<Pair, 4>;

std::vector<Pair> ToStd(const List& list) { return {list.begin(), list.end()}; }

TEST(SmallVectorTest, StaysInlineUpToItsCapacityThenSpillsToTheHeap) {
  List list;
  EXPECT_TRUE(list.empty());
  EXPECT_EQ(list.capacity(), 4u);
  for (int i = 0; i < 4; ++i) list.push_back({i, 10 * i});
  EXPECT_TRUE(list.is_inline());
  EXPECT_EQ(list.size(), 4u);
  list.emplace_back(4, 40);
  EXPECT_FALSE(list.is_inline());
  ASSERT_EQ(list.size(), 5u);
  EXPECT_GE(list.capacity(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(list[i].a, i);
    EXPECT_EQ(list[i].b, 10 * i);
  }
  EXPECT_EQ(list.front().a, 0);
  EXPECT_EQ(list.back().a, 4);
  list.pop_back();
  EXPECT_EQ(list.size(), 4u);
  list.clear();
  EXPECT_TRUE(list.empty());
}

TEST(SmallVectorTest, PushBackOfItsOwnElementWhileGrowing) {
  List list{{1, 2}, {3, 4}, {5, 6}, {7, 8}};
  list.push_back(list[0]);
  ASSERT_EQ(list.size(), 5u);
  EXPECT_EQ(list[4], (Pair{1, 2}));
}

TEST(SmallVectorTest, CopiesAndMovesInlineAndHeapLists) {
  const List small{{1, 1}, {2, 2}};
  List big;
  for (int i = 0; i < 9; ++i) big.push_back({i, -i});
  List small_copy = small;
  List big_copy = big;
  EXPECT_EQ(small_copy, small);
  EXPECT_EQ(big_copy, big);
  big_copy[3].a = 100;  // a deep copy
  EXPECT_EQ(big[3].a, 3);

  List moved_small = std::move(small_copy);
  EXPECT_EQ(moved_small, small);
  EXPECT_TRUE(moved_small.is_inline());
  List moved_big = std::move(big_copy);
  EXPECT_FALSE(moved_big.is_inline());
  EXPECT_EQ(moved_big.size(), 9u);
  EXPECT_EQ(moved_big[3].a, 100);

  // Assignment both ways between inline and heap lists.
  moved_small = big;
  EXPECT_EQ(moved_small, big);
  moved_big = small;
  EXPECT_EQ(moved_big, small);
  moved_big = std::move(moved_small);
  EXPECT_EQ(moved_big, big);
  moved_big = {{7, 7}};
  EXPECT_EQ(ToStd(moved_big), (std::vector<Pair>{{7, 7}}));
}

TEST(SmallVectorTest, VectorInteroperationEraseResizeAndSort) {
  const std::vector<Pair> values{{3, 0}, {1, 0}, {4, 0}, {1, 5}, {5, 0}, {9, 0}};
  List list = values;  // the implicit conversion code written for std::vector uses
  EXPECT_EQ(ToStd(list), values);
  list.erase(list.begin() + 1);
  EXPECT_EQ(ToStd(list), (std::vector<Pair>{{3, 0}, {4, 0}, {1, 5}, {5, 0}, {9, 0}}));
  list.erase(list.begin(), list.begin() + 2);
  EXPECT_EQ(ToStd(list), (std::vector<Pair>{{1, 5}, {5, 0}, {9, 0}}));
  std::sort(list.begin(), list.end(),
            [](const Pair& x, const Pair& y) { return x.a > y.a; });
  EXPECT_EQ(ToStd(list), (std::vector<Pair>{{9, 0}, {5, 0}, {1, 5}}));
  list.resize(5);
  EXPECT_EQ(list[4], Pair{});
  list.resize(1);
  EXPECT_EQ(ToStd(list), (std::vector<Pair>{{9, 0}}));
  list.assign(values.begin(), values.begin() + 2);
  EXPECT_EQ(ToStd(list), (std::vector<Pair>{{3, 0}, {1, 0}}));
  list.reserve(20);
  EXPECT_GE(list.capacity(), 20u);
  EXPECT_EQ(ToStd(list), (std::vector<Pair>{{3, 0}, {1, 0}}));
}

}  // namespace
}  // namespace skeltrack
