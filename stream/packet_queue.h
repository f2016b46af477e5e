// Bounded lock-free single-producer/single-consumer queue between two stage threads.
// A null packet marks the end of the stream.
#pragma once

#include <atomic>
#include <cstddef>

#include <readerwriterqueue/readerwritercircularbuffer.h>

#include "core/frame_packet.h"

namespace doppel::stream {

class PacketQueue {
 public:
  explicit PacketQueue(size_t capacity) : queue_(capacity) {}

  // Blocks while the queue is full. Returns false, dropping the packet, once `abort` is set.
  bool push(PacketPtr packet, const std::atomic<bool>& abort);
  // Never blocks: returns false and leaves `packet` untouched if the queue is full.
  bool try_push(PacketPtr& packet);
  // Blocks until a packet (possibly the null end marker) arrives. Returns false once `abort`
  // is set.
  bool pop(PacketPtr& packet, const std::atomic<bool>& abort);

  size_t capacity() const { return queue_.max_capacity(); }
  // Packets waiting, as of some moment during the call (exact when neither end is moving).
  size_t size() const { return queue_.size_approx(); }

 private:
  moodycamel::BlockingReaderWriterCircularBuffer<PacketPtr> queue_;
};

}  // namespace doppel::stream
