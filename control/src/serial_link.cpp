// The serial line model and packet codec (serial_link.hpp).
#include "trackgrasp/control/serial_link.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

static_assert(std::endian::native == std::endian::little, "the packet codec assumes little-endian");

template <class T>
void put(std::uint8_t*& at, T v) {
  std::memcpy(at, &v, sizeof v);
  at += sizeof v;
}
template <class T>
T get(const std::uint8_t*& at) {
  T v;
  std::memcpy(&v, at, sizeof v);
  at += sizeof v;
  return v;
}

}  // namespace

std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (b << 8));
    for (int k = 0; k < 8; ++k)
      crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

PacketBytes encode_packet(const SetpointPacket& p) {
  PacketBytes out{};
  std::uint8_t* at = out.data();
  put<std::uint8_t>(at, 0xA5);
  put<std::uint8_t>(at, 0x5A);
  put<std::uint16_t>(at, p.seq);
  put<std::int64_t>(at, p.capture_tick);
  for (int i = 0; i < 3; ++i) put<float>(at, static_cast<float>(p.p_W[i]));
  for (int i = 0; i < 3; ++i) put<float>(at, static_cast<float>(p.v_W[i]));
  put<float>(at, static_cast<float>(p.heading_rad));
  put<float>(at, static_cast<float>(p.curvature_1pm));
  put<std::uint16_t>(at, crc16_ccitt({out.data(), kPacketBytes - 2}));
  return out;
}

DecodeStatus decode_packet(std::span<const std::uint8_t> bytes, SetpointPacket& out) {
  if (bytes.size() != kPacketBytes) return DecodeStatus::kWrongSize;
  if (bytes[0] != 0xA5 || bytes[1] != 0x5A) return DecodeStatus::kBadSync;
  std::uint16_t crc = 0;
  std::memcpy(&crc, bytes.data() + kPacketBytes - 2, 2);
  if (crc != crc16_ccitt(bytes.first(kPacketBytes - 2))) return DecodeStatus::kBadCrc;
  const std::uint8_t* at = bytes.data() + 2;
  SetpointPacket p;
  p.seq = get<std::uint16_t>(at);
  p.capture_tick = get<std::int64_t>(at);
  for (int i = 0; i < 3; ++i) p.p_W[i] = get<float>(at);
  for (int i = 0; i < 3; ++i) p.v_W[i] = get<float>(at);
  p.heading_rad = get<float>(at);
  p.curvature_1pm = get<float>(at);
  if (!p.p_W.allFinite() || !p.v_W.allFinite() || !std::isfinite(p.heading_rad) ||
      !std::isfinite(p.curvature_1pm))
    return DecodeStatus::kNonFinite;
  out = p;
  return DecodeStatus::kOk;
}

void SerialLinkParams::validate() const {
  if (baud <= 0) throw core::Error("link", "baud", "a positive baud rate");
  if (!(latency_s >= 0.0) || !std::isfinite(latency_s))
    throw core::Error("link", "latency_s", "a latency ≥ 0 s");
  if (!(jitter_s >= 0.0) || !std::isfinite(jitter_s))
    throw core::Error("link", "jitter_s", "a jitter ≥ 0 s");
  if (!(drop_probability >= 0.0 && drop_probability <= 1.0))
    throw core::Error("link", "drop_probability", "a probability in [0, 1]");
  if (!(corrupt_probability >= 0.0 && corrupt_probability <= 1.0))
    throw core::Error("link", "corrupt_probability", "a probability in [0, 1]");
}

SerialLink::SerialLink(const SerialLinkParams& params) : p_(params), rng_(params.seed) {
  p_.validate();
  in_flight_.reserve(64);
}

core::Ticks SerialLink::transfer_ticks(std::size_t bytes) const {
  // Exact in integers: bytes · 10 bits · ticks/s / baud, rounded up to a whole tick.
  const auto num = static_cast<std::int64_t>(bytes) * 10 * core::kTicksPerSecond;
  return (num + p_.baud - 1) / p_.baud;
}

void SerialLink::send(core::Ticks t, const PacketBytes& bytes) {
  ++sent_;
  // Every packet draws the same three numbers, so one setting does not shift the others.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double drop = u(rng_), corrupt = u(rng_), jitter = u(rng_);
  const std::uint64_t bit = rng_() % (kPacketBytes * 8);
  const core::Ticks start = std::max(t, line_free_);
  const core::Ticks done = start + transfer_ticks(bytes.size());
  line_free_ = done;
  if (drop < p_.drop_probability) {
    ++dropped_;
    return;
  }
  InFlight f{done + core::seconds_to_ticks(p_.latency_s + jitter * p_.jitter_s), bytes};
  if (corrupt < p_.corrupt_probability) {
    ++corrupted_;
    f.bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
  const auto pos = std::upper_bound(in_flight_.begin(), in_flight_.end(), f.arrival,
                                    [](core::Ticks a, const InFlight& x) { return a < x.arrival; });
  in_flight_.insert(pos, f);
}

void SerialLink::deliver_until(core::Ticks t_now,
                               const std::function<void(const PacketBytes&)>& sink) {
  std::size_t n = 0;
  while (n < in_flight_.size() && in_flight_[n].arrival <= t_now) sink(in_flight_[n++].bytes);
  in_flight_.erase(in_flight_.begin(), in_flight_.begin() + static_cast<std::ptrdiff_t>(n));
}

bool PacketReceiver::accept(const PacketBytes& bytes) {
  SetpointPacket p;
  if (decode_packet(bytes, p) != DecodeStatus::kOk) {
    ++rejected_corrupt_;
    return false;
  }
  // Newer modulo 2¹⁶: the forward distance from the last accepted is in [1, 2¹⁵).
  if (has_) {
    const auto ahead = static_cast<std::uint16_t>(p.seq - latest_.seq);
    if (ahead == 0 || ahead >= 0x8000) {
      ++rejected_order_;
      return false;
    }
  }
  latest_ = p;
  has_ = true;
  ++accepted_;
  return true;
}

}  // namespace trackgrasp::control
