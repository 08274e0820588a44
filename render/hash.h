// Hashes that stand in for POV-Ray's random numbers where solidray must repeat itself (area-light
// jitter, media sampling, photon shooting): the same inputs give the same numbers on any thread.
#pragma once

#include <cstdint>

namespace solidray {

// A well-mixed 64-bit hash step (splitmix64's finaliser).
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

}  // namespace solidray
