// A blocking FIFO of fixed capacity between one producer thread and one
// consumer: the decode thread stays at most `capacity` frames ahead, so
// memory is bounded however slow the consumer is. The producer's wait is
// interruptible through a std::stop_token, so a consumer that stops early
// (and requests stop, as std::jthread's destructor does) never leaves the
// producer blocked on a full queue.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <stop_token>
#include <string>

#include "strand/error.hpp"

namespace strand::io {

template <class T>
class BoundedQueue {
 public:
  // Throws InvalidArgument when capacity is 0.
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {
    require(capacity >= 1, ErrorCode::InvalidArgument, "queue capacity", "must be >= 1");
  }
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  // Appends item, waiting while the queue is full. Returns false (item
  // dropped) when stop is requested before there is room.
  bool push(T item, std::stop_token stop) {
    std::unique_lock lock(mutex_);
    if (!notFull_.wait(lock, stop, [&] { return items_.size() < capacity_; })) return false;
    items_.push_back(std::move(item));
    notEmpty_.notify_one();
    return true;
  }

  // Removes the oldest item, waiting while the queue is empty.
  T pop() {
    std::unique_lock lock(mutex_);
    notEmpty_.wait(lock, [&] { return !items_.empty(); });
    T item = std::move(items_.front());
    items_.pop_front();
    notFull_.notify_one();
    return item;
  }

  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  std::size_t capacity() const noexcept { return capacity_; }

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable_any notFull_;
  std::condition_variable_any notEmpty_;
  std::deque<T> items_;
};

}  // namespace strand::io
