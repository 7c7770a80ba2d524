#pragma once
// splitmix64's finaliser: a 64-bit value mixed so that every input bit reaches every output bit
// (Steele, Lea and Flood 2014). Seeds derived from run and component numbers, and fixed
// pseudo-random values keyed by a cell index, come from it.
#include <cstdint>

namespace trackgrasp::core {

inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace trackgrasp::core
