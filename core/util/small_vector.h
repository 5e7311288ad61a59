#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <memory>
#include <type_traits>
#include <vector>

namespace skeltrack {

// A vector of trivially copyable elements that keeps up to N of them in the
// object itself (no heap allocation) and moves them to the heap beyond that
// (the small-size-optimised vector of LLVM's ADT, llvm/ADT/SmallVector.h,
// reduced to the std::vector subset the hot loops use). For short lists built
// and dropped per frame: the centroids of a reconstructed point (one per
// camera).
template <typename T, size_t N>
class SmallVector {
  static_assert(std::is_trivially_copyable_v<T>, "SmallVector holds plain data");
  static_assert(N > 0, "SmallVector needs inline room");

 public:
  using value_type = T;
  using size_type = size_t;
  using difference_type = std::ptrdiff_t;
  using reference = T&;
  using const_reference = const T&;
  using pointer = T*;
  using const_pointer = const T*;
  using iterator = T*;
  using const_iterator = const T*;

  SmallVector() = default;
  SmallVector(std::initializer_list<T> values) { assign(values.begin(), values.end()); }
  template <typename InputIt,
            typename = typename std::iterator_traits<InputIt>::value_type>
  SmallVector(InputIt first, InputIt last) {
    assign(first, last);
  }
  // Implicit, so that code written for std::vector<T> keeps working.
  SmallVector(const std::vector<T>& values) {  // NOLINT(google-explicit-constructor)
    assign(values.begin(), values.end());
  }
  SmallVector(const SmallVector& other) { assign(other.begin(), other.end()); }
  SmallVector(SmallVector&& other) noexcept { MoveFrom(&other); }
  ~SmallVector() { Release(); }

  SmallVector& operator=(const SmallVector& other) {
    if (this != &other) assign(other.begin(), other.end());
    return *this;
  }
  SmallVector& operator=(SmallVector&& other) noexcept {
    if (this != &other) {
      Release();
      MoveFrom(&other);
    }
    return *this;
  }
  SmallVector& operator=(std::initializer_list<T> values) {
    assign(values.begin(), values.end());
    return *this;
  }

  template <typename InputIt>
  void assign(InputIt first, InputIt last) {
    clear();
    for (; first != last; ++first) push_back(*first);
  }
  void assign(std::initializer_list<T> values) { assign(values.begin(), values.end()); }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  size_t capacity() const { return capacity_; }
  // True while the elements are in the object itself.
  bool is_inline() const { return heap_ == nullptr; }

  T* data() { return heap_ != nullptr ? heap_ : Inline(); }
  const T* data() const { return heap_ != nullptr ? heap_ : Inline(); }
  iterator begin() { return data(); }
  iterator end() { return data() + size_; }
  const_iterator begin() const { return data(); }
  const_iterator end() const { return data() + size_; }
  const_iterator cbegin() const { return begin(); }
  const_iterator cend() const { return end(); }

  T& operator[](size_t i) { return data()[i]; }
  const T& operator[](size_t i) const { return data()[i]; }
  T& front() { return data()[0]; }
  const T& front() const { return data()[0]; }
  T& back() { return data()[size_ - 1]; }
  const T& back() const { return data()[size_ - 1]; }

  void reserve(size_t wanted) {
    if (wanted > capacity_) Grow(wanted);
  }
  void push_back(const T& value) {
    if (size_ == capacity_) {
      const T copy = value;  // `value` may live in the storage Grow frees
      Grow(2 * capacity_);
      heap_[size_++] = copy;  // Grow always moves the elements to the heap
      return;
    }
    data()[size_++] = value;
  }
  template <typename... Args>
  T& emplace_back(Args&&... args) {
    push_back(T{std::forward<Args>(args)...});
    return back();
  }
  void pop_back() { --size_; }
  void clear() { size_ = 0; }
  // New elements are value-initialised (or copies of `value`).
  void resize(size_t count) { resize(count, T{}); }
  void resize(size_t count, const T& value) {
    reserve(count);
    for (size_t i = size_; i < count; ++i) data()[i] = value;
    size_ = count;
  }
  iterator erase(const_iterator position) { return erase(position, position + 1); }
  iterator erase(const_iterator first, const_iterator last) {
    T* begin_removed = begin() + (first - cbegin());
    T* end_removed = begin() + (last - cbegin());
    std::copy(end_removed, end(), begin_removed);
    size_ -= static_cast<size_t>(end_removed - begin_removed);
    return begin_removed;
  }

  friend bool operator==(const SmallVector& x, const SmallVector& y) {
    return std::equal(x.begin(), x.end(), y.begin(), y.end());
  }

 private:
  void Grow(size_t wanted) {
    const size_t capacity = std::max({wanted, 2 * capacity_, 2 * N});
    T* heap = std::allocator<T>().allocate(capacity);
    std::uninitialized_copy(begin(), end(), heap);
    if (heap_ != nullptr) std::allocator<T>().deallocate(heap_, capacity_);
    heap_ = heap;
    capacity_ = capacity;
  }
  void Release() {
    if (heap_ != nullptr) std::allocator<T>().deallocate(heap_, capacity_);
    heap_ = nullptr;
    capacity_ = N;
    size_ = 0;
  }
  // Takes other's elements (its heap block, or a copy of its inline ones) and
  // leaves it empty and inline; *this must hold no heap block.
  void MoveFrom(SmallVector* other) {
    if (other->heap_ != nullptr) {
      heap_ = other->heap_;
      capacity_ = other->capacity_;
      other->heap_ = nullptr;
      other->capacity_ = N;
    } else {
      std::copy(other->Inline(), other->Inline() + other->size_, Inline());
    }
    size_ = other->size_;
    other->size_ = 0;
  }

  // The inline elements live in raw storage (T is an implicit-lifetime type),
  // so that an empty list writes nothing there.
  T* Inline() { return reinterpret_cast<T*>(inline_storage_); }
  const T* Inline() const { return reinterpret_cast<const T*>(inline_storage_); }

  alignas(T) unsigned char inline_storage_[N * sizeof(T)];
  T* heap_ = nullptr;  // the elements once they outgrew the inline storage
  size_t size_ = 0;
  size_t capacity_ = N;
};

}  // namespace skeltrack
