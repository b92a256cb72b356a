#pragma once

// The bounded send queue of the server's WebSockets (frame_socket.hpp).
// Frames go out in the order they were sent, except that a state frame sent
// while an older one still waits takes that one's place (a newer state makes
// it worthless), so at most one state frame waits; every other frame (a
// message) waits its turn. At most `limit` frames are held, the one being
// written included; when that is full the stalest waiting frame makes room.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "server/session/state_sink.hpp"

namespace leadtime::server {

class SendQueue {
 public:
  enum class Encoding : std::uint8_t { text, binary };
  struct Frame {
    std::shared_ptr<const std::string> bytes;
    FrameKind kind = FrameKind::message;
    Encoding encoding = Encoding::text;
  };

  // `limit`: at least 2, the frame being written and one waiting.
  explicit SendQueue(std::size_t limit) : limit_(limit < 2 ? 2 : limit) {}

  void push(Frame frame) {
    const auto waiting = frames_.begin() + (writing_ ? 1 : 0);
    if (frame.kind == FrameKind::state) {
      for (auto it = waiting; it != frames_.end(); ++it) {
        if (it->kind == FrameKind::state) {
          *it = std::move(frame);
          return;
        }
      }
    }
    if (frames_.size() >= limit_) frames_.erase(waiting);
    frames_.push_back(std::move(frame));
  }

  // The frame to write next, or being written.
  [[nodiscard]] const Frame& front() const { return frames_.front(); }
  void start_writing() noexcept { writing_ = true; }
  // The frame being written is out.
  void written() {
    writing_ = false;
    frames_.pop_front();
  }
  // The peer is gone: nothing more will be written.
  void clear() noexcept {
    writing_ = false;
    frames_.clear();
  }

  [[nodiscard]] bool writing() const noexcept { return writing_; }
  [[nodiscard]] bool empty() const noexcept { return frames_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return frames_.size(); }
  [[nodiscard]] std::size_t limit() const noexcept { return limit_; }

 private:
  std::size_t limit_;
  std::deque<Frame> frames_;  // front: being written while writing_
  bool writing_ = false;
};

}  // namespace leadtime::server
