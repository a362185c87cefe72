#pragma once
// What both transports (socketcan_transport.cpp, udp_transport.cpp) do alike, whatever carries
// the frames: the receive loop that hands frames up and counts them as data or error frames, and
// the one line that names the bus and the system call that failed. Internal to runtime/.

#include <cerrno>
#include <cstring>
#include <string>

#include "stoft/runtime/can.h"
#include "stoft/runtime/transport.h"

namespace stoft::runtime::detail {

// What a transport's read_one(CanFrame*) found: a frame, nothing usable this time (a frame or
// datagram refused; try again), or nothing waiting.
enum class Read { frame, skipped, none };

// Calls read_one until `capacity` frames are handed up into `frames` or nothing is waiting;
// returns how many. Never blocks, never allocates (as long as read_one does neither).
template <class ReadOne>
int receive_frames(BusCounters& counters, CanFrame* frames, int capacity, ReadOne&& read_one) {
  int n = 0;
  while (n < capacity) {
    CanFrame f;
    const Read got = read_one(&f);
    if (got == Read::none) break;
    if (got == Read::skipped) continue;
    if (f.error) {
      ++counters.error_frames;
    } else {
      ++counters.frames_received;
    }
    frames[n++] = f;
  }
  return n;
}

// "<where>: <call> failed: errno N (text)" into *why, from errno as it is now; false.
inline bool system_error(const std::string& where, const std::string& call, std::string* why) {
  const int e = errno;
  if (why) *why = where + ": " + call + " failed: errno " + std::to_string(e) + " (" + std::strerror(e) + ")";
  return false;
}

}  // namespace stoft::runtime::detail
