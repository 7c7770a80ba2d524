// The MCAP writer against the specification's layout (mcap.dev/spec), read back with a minimal
// reader written here from the same tables; the independent reader (@mcap/core) reads a whole
// recording in tests/apps/sim_record_cli_test.cpp.
#include "trackgrasp/core/mcap_writer.hpp"

#include <gtest/gtest.h>
#include <zstd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

McapWriter::Options options(std::size_t chunk_size_bytes, std::string library = "trackgrasp") {
  McapWriter::Options o;
  o.chunk_size_bytes = chunk_size_bytes;
  o.library = std::move(library);
  return o;
}

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

Bytes read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

std::uint64_t le(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

struct Record {
  std::uint8_t op;
  std::size_t offset;  // of the opcode
  std::span<const std::uint8_t> content;
};

/// The records in bytes [begin, end), which must hold whole records.
std::vector<Record> records(std::span<const std::uint8_t> b, std::size_t begin, std::size_t end) {
  std::vector<Record> out;
  for (std::size_t at = begin; at < end;) {
    EXPECT_LE(at + 9, end) << "a record header past the end at " << at;
    const std::uint64_t n = le(&b[at + 1], 8);
    EXPECT_LE(at + 9 + n, end) << "a record past the end at " << at;
    out.push_back({b[at], at, b.subspan(at + 9, n)});
    at += 9 + n;
  }
  return out;
}

std::string str_at(std::span<const std::uint8_t> c, std::size_t& at) {
  const std::size_t n = le(&c[at], 4);
  std::string s(reinterpret_cast<const char*>(&c[at + 4]), n);
  at += 4 + n;
  return s;
}

class McapWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("mcap_writer_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

/// Magic both ends, the footer's offsets and CRC, the Data End CRC; returns the summary's records.
std::vector<Record> check_frame(const Bytes& b) {
  EXPECT_GE(b.size(), 8u + 9 + 9 + 20 + 8);
  EXPECT_EQ(std::memcmp(b.data(), kMagic, 8), 0);
  EXPECT_EQ(std::memcmp(b.data() + b.size() - 8, kMagic, 8), 0);
  const std::size_t footer = b.size() - 8 - 29;
  EXPECT_EQ(b[footer], 0x02);
  EXPECT_EQ(le(&b[footer + 1], 8), 20u);
  const std::uint64_t summary_start = le(&b[footer + 9], 8);
  const std::uint64_t offsets_start = le(&b[footer + 17], 8);
  const std::uint32_t summary_crc = static_cast<std::uint32_t>(le(&b[footer + 25], 4));
  // The summary CRC: from the summary's start through the footer's summary_offset_start.
  EXPECT_EQ(summary_crc, crc32(std::span(b).subspan(summary_start, footer + 25 - summary_start)));
  // Data End: the record just before the summary; its CRC covers every byte before it.
  const std::size_t data_end = summary_start - 13;
  EXPECT_EQ(b[data_end], 0x0F);
  EXPECT_EQ(le(&b[data_end + 9], 4), crc32(std::span(b).subspan(0, data_end)));
  // Every summary offset names a group of records of its opcode.
  const auto summary = records(b, summary_start, offsets_start);
  for (const Record& r : records(b, offsets_start, footer)) {
    EXPECT_EQ(r.op, 0x0E);
    const std::uint8_t op = r.content[0];
    const std::uint64_t start = le(&r.content[1], 8), length = le(&r.content[9], 8);
    for (const Record& g : records(b, start, start + length)) EXPECT_EQ(g.op, op);
  }
  return summary;
}

TEST(Crc32, IsTheIeeeCrcOfTheCheckStringAndIncremental) {
  const std::string s = "123456789";
  const std::span<const std::uint8_t> b(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  EXPECT_EQ(crc32(b), 0xCBF43926u);  // the CRC-32 catalogue's check value
  EXPECT_EQ(crc32(b.subspan(4), crc32(b.subspan(0, 4))), 0xCBF43926u);
  EXPECT_EQ(crc32({}), 0u);
}

TEST_F(McapWriterTest, AZeroMessageFileIsValidWithStatisticsOfNothing) {
  const fs::path p = dir_ / "empty.mcap";
  {
    McapWriter w(p, options(1 << 20, "test"));
    w.finish();
    EXPECT_EQ(w.bytes_written(), fs::file_size(p));
  }
  const Bytes b = read_all(p);
  const auto data = records(b, 8, b.size() - 8);
  ASSERT_GE(data.size(), 3u);
  EXPECT_EQ(data.front().op, 0x01);  // Header: profile "", library "test"
  std::size_t at = 0;
  EXPECT_EQ(str_at(data.front().content, at), "");
  EXPECT_EQ(str_at(data.front().content, at), "test");
  EXPECT_EQ(data[1].op, 0x0F);  // Data End right after the header: no chunk
  const auto summary = check_frame(b);
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].op, 0x0B);
  EXPECT_EQ(le(&summary[0].content[0], 8), 0u);  // message_count
  EXPECT_EQ(summary[0].content.size(), 8u + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4);
}

TEST_F(McapWriterTest, MessagesAreChunkedIndexedAndCountedPerChannel) {
  const fs::path p = dir_ / "two.mcap";
  McapWriter w(p, options(1024));
  const std::uint16_t s = w.add_schema("s", "jsonschema", "{}");
  const std::uint16_t a = w.add_channel(s, "/a", "json");
  const std::uint16_t c = w.add_channel(s, "/c", "json", {{"k", "v"}});
  w.add_metadata("run", {{"seed", "1"}});
  std::map<std::uint64_t, std::pair<std::uint16_t, std::string>> sent;  // by log time
  for (int i = 0; i < 100; ++i) {
    const std::uint16_t ch = i % 3 == 0 ? c : a;
    const std::string msg =
        "{\"i\":" + std::to_string(i) + ",\"pad\":\"" + std::string(40, 'x') + "\"}";
    w.write(ch, 1000u * static_cast<std::uint64_t>(i), msg);
    sent[1000u * static_cast<std::uint64_t>(i)] = {ch, msg};
  }
  w.finish();
  EXPECT_EQ(w.statistics().message_count, 100u);
  EXPECT_EQ(w.statistics().channel_message_counts.at(c), 34u);
  EXPECT_GT(w.statistics().chunk_count, 3u);  // 1 KiB chunks of ~70-byte messages

  const Bytes b = read_all(p);
  const auto summary = check_frame(b);
  std::map<std::uint8_t, int> ops;
  std::size_t seen = 0;
  for (const Record& r : summary) {
    ++ops[r.op];
    if (r.op != 0x08) continue;  // Chunk Index → the chunk and its message indexes
    const std::uint64_t offset = le(&r.content[16], 8), length = le(&r.content[24], 8);
    const Record chunk = records(b, offset, offset + length).at(0);
    ASSERT_EQ(chunk.op, 0x06);
    const std::uint64_t usize = le(&chunk.content[16], 8);
    std::size_t at = 28;
    EXPECT_EQ(str_at(chunk.content, at), "zstd");
    const std::uint64_t csize = le(&chunk.content[at], 8);
    Bytes inner(usize);
    ASSERT_EQ(ZSTD_decompress(inner.data(), usize, &chunk.content[at + 8], csize), usize);
    EXPECT_EQ(le(&chunk.content[24], 4), crc32(inner));  // uncompressed_crc
    const std::size_t map_bytes = le(&r.content[32], 4);
    for (std::size_t k = 0; k < map_bytes; k += 10) {
      const std::uint64_t index_at = le(&r.content[36 + k + 2], 8);
      const Record mi = records(b, index_at, index_at + 9 + le(&b[index_at + 1], 8)).at(0);
      ASSERT_EQ(mi.op, 0x07);
      const auto channel = static_cast<std::uint16_t>(le(&mi.content[0], 2));
      EXPECT_EQ(channel, le(&r.content[36 + k], 2));
      const std::size_t n = le(&mi.content[2], 4) / 16;
      for (std::size_t e = 0; e < n; ++e, ++seen) {  // each entry: a Message record in the chunk
        const std::uint64_t t = le(&mi.content[6 + 16 * e], 8),
                            off = le(&mi.content[14 + 16 * e], 8);
        ASSERT_EQ(inner.at(off), 0x05);
        const std::uint64_t len = le(&inner[off + 1], 8);
        EXPECT_EQ(le(&inner[off + 9], 2), channel);
        EXPECT_EQ(le(&inner[off + 15], 8), t);
        const std::string data(reinterpret_cast<const char*>(&inner[off + 9 + 22]), len - 22);
        EXPECT_EQ(sent.at(t), std::make_pair(channel, data));
      }
    }
  }
  EXPECT_EQ(seen, 100u);
  EXPECT_EQ(ops[0x03], 1);  // the schema, both channels, the statistics and the metadata index
  EXPECT_EQ(ops[0x04], 2);
  EXPECT_EQ(ops[0x0B], 1);
  EXPECT_EQ(ops[0x0D], 1);
  EXPECT_EQ(ops[0x08], static_cast<int>(w.statistics().chunk_count));
}

TEST_F(McapWriterTest, TheSameCallsGiveTheSameBytes) {
  const auto make = [&](const fs::path& p) {
    McapWriter w(p, options(4096));
    const std::uint16_t ch = w.add_channel(w.add_schema("s", "jsonschema", "{}"), "/t", "json");
    for (std::uint64_t i = 0; i < 500; ++i)
      w.write(ch, i * 7, "{\"v\":" + std::to_string(i * i) + "}");
    w.finish();
    return read_all(p);
  };
  EXPECT_EQ(make(dir_ / "a.mcap"), make(dir_ / "b.mcap"));
}

TEST_F(McapWriterTest, RefusesTimeGoingBackwardsAndUnknownChannelsAndLeavesNoFileUnfinished) {
  const fs::path p = dir_ / "bad.mcap";
  {
    McapWriter w(p);
    const std::uint16_t ch = w.add_channel(0, "/t", "json");
    w.write(ch, 10, "{}");
    EXPECT_THROW(w.write(ch, 9, "{}"), Error);
    EXPECT_THROW(w.write(static_cast<std::uint16_t>(ch + 1), 11, "{}"), Error);
    EXPECT_THROW(w.add_channel(5, "/u", "json"), Error);  // no schema 5
  }                                                       // never finished
  EXPECT_FALSE(fs::exists(p));
  for (const auto& e : fs::directory_iterator(dir_)) ADD_FAILURE() << "left behind: " << e.path();
  EXPECT_THROW(McapWriter(dir_ / "no" / "such" / "dir.mcap"), Error);
  EXPECT_THROW(McapWriter(dir_ / "x.mcap", options(10)), Error);
}

}  // namespace
}  // namespace trackgrasp::core
