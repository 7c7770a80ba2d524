#pragma once
// The host → trajectory-generator serial line (issue 5): the packet and its byte layout, a
// CRC-16, and a seeded model of the line (8N1 transfer time, latency, jitter, drops,
// corruption). Corrupt and out-of-order packets are rejected and counted by the receiver.
//
//     SerialLink link({.baud = 38400, .latency_s = 0.002, .drop_probability = 0.01});
//     link.send(t, encode_packet(p));               // host side, at tick t
//     link.deliver_until(t_now, [&](auto bytes) { receiver.accept(bytes); });
//
// Byte layout (little-endian, 46 bytes): sync 0xA5 0x5A | seq u16 | capture tick i64 |
// position xyz f32 (m) | velocity xyz f32 (m/s) | heading f32 (rad) | curvature f32 (1/m) |
// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of every byte before it. f32 keeps the packet
// short (12 ms at 38400 baud) and resolves a position to 0.03 µm over a metre.
#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <span>
#include <vector>

#include "trackgrasp/core/geometry.hpp"
#include "trackgrasp/core/ticks.hpp"

namespace trackgrasp::control {

inline constexpr std::size_t kPacketBytes = 46;
using PacketBytes = std::array<std::uint8_t, kPacketBytes>;

struct SetpointPacket {
  std::uint16_t seq = 0;
  core::Ticks capture_tick = 0;
  core::Vec3 p_W = core::Vec3::Zero();
  core::Vec3 v_W = core::Vec3::Zero();
  double heading_rad = 0.0;
  double curvature_1pm = 0.0;
};

/// CRC-16/CCITT-FALSE of `bytes` (check value of "123456789" is 0x29B1).
std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes);

PacketBytes encode_packet(const SetpointPacket& p);

/// kNonFinite: the CRC holds but a position, velocity, heading or curvature is NaN or
/// infinite (a host bug, never line noise): such a setpoint must not reach the servos.
enum class DecodeStatus { kOk, kBadSync, kBadCrc, kWrongSize, kNonFinite };
/// Decodes `bytes`; `out` is set only on kOk.
DecodeStatus decode_packet(std::span<const std::uint8_t> bytes, SetpointPacket& out);

struct SerialLinkParams {
  int baud = 38400;                  // 8N1: 10 bit times per byte
  double latency_s = 0.0;            // fixed, added to the transfer time
  double jitter_s = 0.0;             // uniform in [0, jitter_s), added
  double drop_probability = 0.0;     // a packet never arrives
  double corrupt_probability = 0.0;  // one random bit of the packet is flipped
  std::uint64_t seed = 1;
  /// Throws core::Error("link", field, ...) for a non-positive baud, negative times or a
  /// probability outside [0, 1].
  void validate() const;
};

/// The line: packets leave one after the other (a byte cannot start before the previous one
/// is out), each arrives transfer + latency + jitter after it left. Deterministic for a seed.
class SerialLink {
 public:
  explicit SerialLink(const SerialLinkParams& params);
  /// The transfer time of `bytes` bytes in ticks: bytes · 10 / baud.
  core::Ticks transfer_ticks(std::size_t bytes) const;
  /// Queues a packet given to the line at tick t (t non-decreasing).
  void send(core::Ticks t, const PacketBytes& bytes);
  /// Hands every packet that has arrived by t_now to `sink`, in arrival order.
  void deliver_until(core::Ticks t_now, const std::function<void(const PacketBytes&)>& sink);
  std::size_t sent() const { return sent_; }
  std::size_t dropped() const { return dropped_; }
  std::size_t corrupted() const { return corrupted_; }
  /// Sent, not dropped, not yet delivered.
  std::size_t in_flight() const { return in_flight_.size(); }

 private:
  struct InFlight {
    core::Ticks arrival;
    PacketBytes bytes;
  };
  SerialLinkParams p_;
  std::mt19937_64 rng_;
  core::Ticks line_free_ = 0;        // when the UART can start the next packet
  std::vector<InFlight> in_flight_;  // sorted by arrival
  std::size_t sent_ = 0, dropped_ = 0, corrupted_ = 0;
};

/// The trajectory generator's reader: keeps the newest valid packet, rejecting corrupt ones
/// (any status but kOk, kNonFinite included)
/// and those not newer than the last accepted (sequence numbers compared modulo 2¹⁶).
class PacketReceiver {
 public:
  /// True when the packet was accepted as the new setpoint.
  bool accept(const PacketBytes& bytes);
  bool has_setpoint() const { return has_; }
  const SetpointPacket& latest() const { return latest_; }
  std::size_t accepted() const { return accepted_; }
  std::size_t rejected_corrupt() const { return rejected_corrupt_; }
  std::size_t rejected_out_of_order() const { return rejected_order_; }

 private:
  bool has_ = false;
  SetpointPacket latest_;
  std::size_t accepted_ = 0, rejected_corrupt_ = 0, rejected_order_ = 0;
};

}  // namespace trackgrasp::control
