// The host → trajectory-generator serial packets (control/serial_link.hpp): the bytes are cut
// into chunks of arbitrary sizes (each chunk's size comes from the input itself) and every
// chunk goes to decode_packet; every whole 46-byte chunk also goes to one PacketReceiver. A
// decoded packet must re-encode to the same bytes, and the receiver's counters must add up.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "trackgrasp/control/serial_link.hpp"

namespace tg = trackgrasp;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using tg::control::DecodeStatus;
  tg::control::PacketReceiver receiver;
  std::size_t offered = 0;
  std::size_t at = 0;
  while (at < size) {
    // The first byte of each chunk picks its length: 46 (a whole packet) for even values,
    // otherwise 0..127 bytes, so both whole and torn packets are common.
    const std::uint8_t pick = data[at++];
    const std::size_t want = (pick & 1) == 0 ? tg::control::kPacketBytes : pick >> 1;
    const std::size_t n = std::min(want, size - at);
    const std::span<const std::uint8_t> chunk(data + at, n);
    at += n;
    tg::control::SetpointPacket p;
    const DecodeStatus s = tg::control::decode_packet(chunk, p);
    if (s == DecodeStatus::kOk) {
      if (n != tg::control::kPacketBytes) std::abort();
      const tg::control::PacketBytes again = tg::control::encode_packet(p);
      if (std::memcmp(again.data(), chunk.data(), n) != 0) std::abort();
    }
    if (n == tg::control::kPacketBytes) {
      tg::control::PacketBytes bytes;
      std::memcpy(bytes.data(), chunk.data(), n);
      const bool accepted = receiver.accept(bytes);
      ++offered;
      if (accepted && s != DecodeStatus::kOk) std::abort();
    }
  }
  if (receiver.accepted() + receiver.rejected_corrupt() + receiver.rejected_out_of_order() !=
      offered)
    std::abort();
  return 0;
}
