// The serial line (control/serial_link.hpp): codec round trip, CRC against every single-bit
// corruption, transfer time, drop and corruption rates, out-of-order rejection, errors.
#include "trackgrasp/control/serial_link.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <span>
#include <string>
#include <vector>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::control {
namespace {

SetpointPacket sample(std::uint16_t seq) {
  SetpointPacket p;
  p.seq = seq;
  p.capture_tick = 123456789012LL;
  p.p_W = core::Vec3(0.58, -0.125, 0.01);
  p.v_W = core::Vec3(0.3, 0.01, -0.002);
  p.heading_rad = 1.25;
  p.curvature_1pm = 3.3333;
  return p;
}

TEST(SerialLink, Crc16MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc16_ccitt({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0x29B1);
}

TEST(SerialLink, PacketRoundTripsToFloatPrecision) {
  const SetpointPacket p = sample(7);
  SetpointPacket q;
  ASSERT_EQ(decode_packet(encode_packet(p), q), DecodeStatus::kOk);
  EXPECT_EQ(q.seq, 7);
  EXPECT_EQ(q.capture_tick, p.capture_tick);
  EXPECT_LT((q.p_W - p.p_W).norm(), 1e-7);
  EXPECT_LT((q.v_W - p.v_W).norm(), 1e-7);
  EXPECT_NEAR(q.heading_rad, 1.25, 1e-6);
  EXPECT_NEAR(q.curvature_1pm, 3.3333, 1e-6);
}

TEST(SerialLink, CrcRejectsEverySingleBitCorruption) {
  const PacketBytes good = encode_packet(sample(9));
  for (std::size_t bit = 0; bit < kPacketBytes * 8; ++bit) {
    PacketBytes bad = good;
    bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    SetpointPacket q;
    EXPECT_NE(decode_packet(bad, q), DecodeStatus::kOk) << "bit " << bit;
  }
}

TEST(SerialLink, PacketsArriveAfterTransferPlusLatencyOneAfterTheOther) {
  SerialLink link({.baud = 38400, .latency_s = 0.002});
  const core::Ticks transfer = link.transfer_ticks(kPacketBytes);
  EXPECT_EQ(transfer, (46 * 10 * core::kTicksPerSecond + 38399) / 38400);  // 11.98 ms
  link.send(0, encode_packet(sample(1)));
  link.send(0, encode_packet(sample(2)));  // queued behind the first
  std::vector<core::Ticks> arrivals;
  for (core::Ticks t = 0; t < core::kTicksPerSecond; t += core::kTicksPerMicrosecond * 10)
    link.deliver_until(t, [&](const PacketBytes&) { arrivals.push_back(t); });
  ASSERT_EQ(arrivals.size(), 2u);
  const core::Ticks latency = core::seconds_to_ticks(0.002);
  EXPECT_NEAR(static_cast<double>(arrivals[0]), static_cast<double>(transfer + latency), 60.0);
  EXPECT_NEAR(static_cast<double>(arrivals[1]), static_cast<double>(2 * transfer + latency), 60.0);
}

TEST(SerialLink, DropAndCorruptionRatesMatchTheirSettingsAndTheReceiverCounts) {
  SerialLink link({.drop_probability = 0.1, .corrupt_probability = 0.05, .seed = 3});
  PacketReceiver rx;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const core::Ticks t = core::cycles_to_ticks(k);
    link.send(t, encode_packet(sample(static_cast<std::uint16_t>(k))));
    link.deliver_until(t, [&](const PacketBytes& b) { rx.accept(b); });
  }
  link.deliver_until(core::cycles_to_ticks(n + 60), [&](const PacketBytes& b) { rx.accept(b); });
  EXPECT_NEAR(static_cast<double>(link.dropped()) / n, 0.1, 0.01);
  EXPECT_NEAR(static_cast<double>(link.corrupted()) / (n - link.dropped()), 0.05, 0.008);
  EXPECT_EQ(rx.rejected_corrupt(), link.corrupted());
  EXPECT_EQ(rx.accepted() + rx.rejected_corrupt() + rx.rejected_out_of_order(), n - link.dropped());
  EXPECT_EQ(rx.rejected_out_of_order(), 0u);  // no jitter: arrivals keep their order
}

TEST(SerialLink, ReceiverRejectsOldAndRepeatedSequenceNumbersAcrossTheWrap) {
  PacketReceiver rx;
  EXPECT_TRUE(rx.accept(encode_packet(sample(65534))));
  EXPECT_TRUE(rx.accept(encode_packet(sample(1))));       // wrapped forward
  EXPECT_FALSE(rx.accept(encode_packet(sample(65535))));  // older
  EXPECT_FALSE(rx.accept(encode_packet(sample(1))));      // repeated
  EXPECT_TRUE(rx.accept(encode_packet(sample(2))));
  EXPECT_EQ(rx.rejected_out_of_order(), 2u);
  EXPECT_EQ(rx.latest().seq, 2);
}

// A CRC-valid packet can still carry NaN or infinity (a host bug, not line noise): the
// receiver must never hand such a setpoint to the trajectory generator.
TEST(SerialLink, PacketsWithNonFiniteNumbersAreRejectedAsCorrupt) {
  PacketReceiver rx;
  ASSERT_TRUE(rx.accept(encode_packet(sample(1))));
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(), 1e39 /* inf as f32 */};
  std::uint16_t seq = 2;
  for (const double v : bad)
    for (int field = 0; field < 8; ++field) {
      SetpointPacket p = sample(seq++);
      if (field < 3)
        p.p_W[field] = v;
      else if (field < 6)
        p.v_W[field - 3] = v;
      else if (field == 6)
        p.heading_rad = v;
      else
        p.curvature_1pm = v;
      SetpointPacket out;
      EXPECT_EQ(decode_packet(encode_packet(p), out), DecodeStatus::kNonFinite)
          << "field " << field << " = " << v;
      EXPECT_FALSE(rx.accept(encode_packet(p)));
    }
  EXPECT_EQ(rx.rejected_corrupt(), 24u);
  EXPECT_EQ(rx.latest().seq, 1);
  EXPECT_TRUE(rx.latest().p_W.allFinite());
}

// Torn and oversized chunks (what fuzz/fuzz_packet feeds) are kWrongSize, never read past.
TEST(SerialLink, DecodeRefusesEverySizeButTheOneOfAPacket) {
  const PacketBytes good = encode_packet(sample(3));
  std::vector<std::uint8_t> bytes(good.begin(), good.end());
  bytes.resize(2 * kPacketBytes, 0);
  for (std::size_t n = 0; n <= bytes.size(); ++n) {
    SetpointPacket out;
    const DecodeStatus s = decode_packet(std::span(bytes.data(), n), out);
    EXPECT_EQ(s, n == kPacketBytes ? DecodeStatus::kOk : DecodeStatus::kWrongSize) << n;
  }
}

TEST(SerialLink, BadParametersAreErrorsNamingTheField) {
  auto field_of = [](SerialLinkParams p) {
    try {
      SerialLink link(p);
    } catch (const core::Error& e) {
      return e.field();
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of({.baud = 0}), "baud");
  EXPECT_EQ(field_of({.latency_s = -1.0}), "latency_s");
  EXPECT_EQ(field_of({.drop_probability = 1.5}), "drop_probability");
  EXPECT_EQ(field_of({.corrupt_probability = -0.1}), "corrupt_probability");
  EXPECT_EQ(field_of({}), "no error");
}

}  // namespace
}  // namespace trackgrasp::control
