// The MCAP writer (mcap_writer.hpp), from the specification's record tables (mcap.dev/spec).
#include "trackgrasp/core/mcap_writer.hpp"

#include <zstd.h>

#include <array>
#include <tuple>

#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// The spec's opcodes.
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

// Little-endian serialization into a byte vector, with records whose length is patched at end.
struct Out {
  std::vector<std::uint8_t>& b;
  void u8(std::uint8_t v) { b.push_back(v); }
  void le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void raw(std::span<const std::uint8_t> s) { b.insert(b.end(), s.begin(), s.end()); }
  void raw(std::string_view s) { b.insert(b.end(), s.begin(), s.end()); }
  void str(std::string_view s) {  // String and uint32-prefixed Bytes
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s);
  }
  void string_map(const std::map<std::string, std::string>& m) {
    const std::size_t at = b.size();
    u32(0);
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
    patch(at, b.size() - at - 4, 4);
  }
  void u16_u64_map(const std::map<std::uint16_t, std::uint64_t>& m) {
    u32(static_cast<std::uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) {
      u16(k);
      u64(v);
    }
  }
  /// Starts a record; returns where its length goes (for end()).
  std::size_t begin(Op op) {
    u8(op);
    const std::size_t at = b.size();
    u64(0);
    return at;
  }
  void end(std::size_t at) { patch(at, b.size() - at - 8, 8); }
  void patch(std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
};

struct ChunkIndexEntry {
  std::uint64_t start_time, end_time, offset, length;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length, compressed_size, uncompressed_size;
};

struct MetadataIndexEntry {
  std::uint64_t offset, length;
  std::string name;
};

struct ChannelState {
  std::uint32_t sequence = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> index;  // this chunk: (log_time, offset)
};

struct ZstdFree {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  std::uint32_t c = ~crc;
  for (const std::uint8_t x : bytes) c = kCrcTable[(c ^ x) & 0xFFu] ^ (c >> 8);
  return ~c;
}

struct McapWriter::Impl {
  Impl(std::filesystem::path target, Options o) : file(std::move(target)), opt(std::move(o)) {}
  AtomicFile file;
  Options opt;
  std::unique_ptr<ZSTD_CCtx, ZstdFree> cctx{ZSTD_createCCtx()};
  std::vector<std::uint8_t> chunk, compressed, scratch;
  std::vector<std::vector<std::uint8_t>> schemas, channels;  // whole records, for the summary
  std::vector<ChannelState> state;                           // by channel id − 1
  std::uint64_t chunk_start = 0, chunk_end = 0, last_log_time = 0;
  bool chunk_has_message = false, in_summary = false, finished = false;
  std::vector<ChunkIndexEntry> chunk_indexes;
  std::vector<MetadataIndexEntry> metadata_indexes;
  std::uint32_t data_crc = 0, summary_crc = 0;
};

McapWriter::McapWriter(std::filesystem::path target, Options options) {
  if (options.chunk_size_bytes < 1024 || options.chunk_size_bytes > (std::size_t{1} << 30))
    throw Error("mcap", "chunk_size_bytes", "a chunk size in [1 KiB, 1 GiB]");
  if (options.zstd_level < 1 || options.zstd_level > 19)
    throw Error("mcap", "zstd_level", "a zstd level in [1, 19]");
  impl_ = std::make_unique<Impl>(std::move(target), std::move(options));
  if (!impl_->cctx) throw Error("mcap", "zstd", "a zstd compression context");
  impl_->chunk.reserve(impl_->opt.chunk_size_bytes + (std::size_t{1} << 16));
  std::vector<std::uint8_t>& s = impl_->scratch;
  Out o{s};
  o.raw(kMagic);
  const std::size_t at = o.begin(kHeader);
  o.str(impl_->opt.profile);
  o.str(impl_->opt.library);
  o.end(at);
  emit(s);
  s.clear();
}

McapWriter::~McapWriter() = default;

void McapWriter::emit(std::span<const std::uint8_t> bytes) {
  impl_->file.stream().write(reinterpret_cast<const char*>(bytes.data()),
                             static_cast<std::streamsize>(bytes.size()));
  position_ += bytes.size();
  std::uint32_t& crc = impl_->in_summary ? impl_->summary_crc : impl_->data_crc;
  crc = crc32(bytes, crc);
}

namespace {
/// A whole record: the opcode, the length and what `fill` writes.
template <class Fill>
std::vector<std::uint8_t> record_of(Op op, Fill fill) {
  std::vector<std::uint8_t> rec;
  Out o{rec};
  const std::size_t at = o.begin(op);
  fill(o);
  o.end(at);
  return rec;
}
/// The id the next Schema or Channel gets (ids from 1), `kept` the ones so far.
std::uint16_t next_id(const std::vector<std::vector<std::uint8_t>>& kept, bool finished,
                      const char* what) {
  if (finished) throw Error("mcap", what, "a writer not yet finished");
  if (kept.size() >= 0xFFFF) throw Error("mcap", what, "at most 65535 of them");
  return static_cast<std::uint16_t>(kept.size() + 1);
}
}  // namespace

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::string_view data) {
  Impl& m = *impl_;
  const std::uint16_t id = next_id(m.schemas, m.finished, "schema");
  m.schemas.push_back(record_of(kSchema, [&](Out& o) {
    o.u16(id);
    o.str(name);
    o.str(encoding);
    o.str(data);
  }));
  m.chunk.insert(m.chunk.end(), m.schemas.back().begin(), m.schemas.back().end());
  stats_.schema_count = id;
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  Impl& m = *impl_;
  const std::uint16_t id = next_id(m.channels, m.finished, "channel");
  if (schema_id > m.schemas.size())
    throw Error("mcap", "schema_id", "0 or an id that add_schema returned");
  m.channels.push_back(record_of(kChannel, [&](Out& o) {
    o.u16(id);
    o.u16(schema_id);
    o.str(topic);
    o.str(message_encoding);
    o.string_map(metadata);
  }));
  m.chunk.insert(m.chunk.end(), m.channels.back().begin(), m.channels.back().end());
  m.state.emplace_back();
  stats_.channel_count = id;
  stats_.channel_message_counts[id] = 0;
  return id;
}

void McapWriter::add_metadata(std::string_view name,
                              const std::map<std::string, std::string>& metadata) {
  Impl& m = *impl_;
  if (m.finished) throw Error("mcap", "add_metadata", "a writer not yet finished");
  if (!m.chunk.empty()) close_chunk();
  std::vector<std::uint8_t>& s = m.scratch;
  Out o{s};
  const std::size_t at = o.begin(kMetadata);
  o.str(name);
  o.string_map(metadata);
  o.end(at);
  m.metadata_indexes.push_back({position_, s.size(), std::string(name)});
  emit(s);
  s.clear();
  ++stats_.metadata_count;
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns,
                       std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  Impl& m = *impl_;
  if (m.finished) throw Error("mcap", "write", "a writer not yet finished");
  if (channel_id == 0 || channel_id > m.state.size())
    throw Error("mcap", "channel_id", "an id that add_channel returned");
  if (stats_.message_count > 0 && log_time_ns < m.last_log_time)
    throw Error("mcap", "log_time",
                "log times that never decrease (" + std::to_string(log_time_ns) + " ns after " +
                    std::to_string(m.last_log_time) + " ns)");
  ChannelState& ch = m.state[channel_id - 1u];
  ch.index.emplace_back(log_time_ns, m.chunk.size());
  Out o{m.chunk};
  const std::size_t at = o.begin(kMessage);
  o.u16(channel_id);
  o.u32(ch.sequence++);
  o.u64(log_time_ns);
  o.u64(publish_time_ns);
  o.raw(data);
  o.end(at);
  if (!m.chunk_has_message) m.chunk_start = log_time_ns;
  m.chunk_end = log_time_ns;
  m.chunk_has_message = true;
  m.last_log_time = log_time_ns;
  if (stats_.message_count == 0) stats_.message_start_time = log_time_ns;
  stats_.message_end_time = log_time_ns;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (m.chunk.size() >= m.opt.chunk_size_bytes) close_chunk();
}

void McapWriter::close_chunk() {
  Impl& m = *impl_;
  if (m.chunk.empty()) return;
  m.compressed.resize(ZSTD_compressBound(m.chunk.size()));
  ZSTD_CCtx_reset(m.cctx.get(), ZSTD_reset_session_and_parameters);
  ZSTD_CCtx_setParameter(m.cctx.get(), ZSTD_c_compressionLevel, m.opt.zstd_level);
  const std::size_t n = ZSTD_compress2(m.cctx.get(), m.compressed.data(), m.compressed.size(),
                                       m.chunk.data(), m.chunk.size());
  if (ZSTD_isError(n))
    throw Error(m.file.target().string(), "zstd",
                std::string("compression: ") + ZSTD_getErrorName(n));
  const std::uint64_t start = m.chunk_has_message ? m.chunk_start : 0;
  const std::uint64_t end = m.chunk_has_message ? m.chunk_end : 0;
  ChunkIndexEntry e{start, end, position_, 0, {}, 0, n, m.chunk.size()};
  std::vector<std::uint8_t>& s = m.scratch;
  Out o{s};
  const std::size_t at = o.begin(kChunk);
  o.u64(start);
  o.u64(end);
  o.u64(m.chunk.size());
  o.u32(crc32(m.chunk));
  o.str("zstd");
  o.u64(n);
  o.raw(std::span<const std::uint8_t>(m.compressed.data(), n));
  o.end(at);
  e.length = s.size();
  emit(s);
  s.clear();
  // One Message Index per channel with messages in the chunk, by channel id.
  for (std::size_t i = 0; i < m.state.size(); ++i) {
    auto& index = m.state[i].index;
    if (index.empty()) continue;
    const auto id = static_cast<std::uint16_t>(i + 1);
    e.message_index_offsets[id] = position_;
    const std::size_t rec = o.begin(kMessageIndex);
    o.u16(id);
    o.u32(static_cast<std::uint32_t>(index.size() * 16));
    for (const auto& [t, off] : index) {
      o.u64(t);
      o.u64(off);
    }
    o.end(rec);
    e.message_index_length += s.size();
    emit(s);
    s.clear();
    index.clear();
  }
  m.chunk_indexes.push_back(std::move(e));
  ++stats_.chunk_count;
  m.chunk.clear();
  m.chunk_has_message = false;
}

void McapWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) throw Error("mcap", "finish", "a writer not yet finished");
  close_chunk();
  std::vector<std::uint8_t>& s = m.scratch;
  Out o{s};
  const std::size_t at = o.begin(kDataEnd);
  o.u32(m.data_crc);
  o.end(at);
  emit(s);
  s.clear();
  write_summary();
  m.finished = true;
  m.file.commit();
}

void McapWriter::write_summary() {
  Impl& m = *impl_;
  m.in_summary = true;
  const std::uint64_t summary_start = position_;
  std::vector<std::uint8_t>& s = m.scratch;
  Out o{s};
  std::vector<std::tuple<Op, std::uint64_t, std::uint64_t>> groups;  // opcode, start, length
  const auto group = [&](Op op, const auto& build) {
    const std::uint64_t start = position_;
    build();
    if (s.empty()) return;
    groups.emplace_back(op, start, s.size());
    emit(s);
    s.clear();
  };
  group(kSchema, [&] {
    for (const auto& r : m.schemas) o.raw(r);
  });
  group(kChannel, [&] {
    for (const auto& r : m.channels) o.raw(r);
  });
  group(kStatistics, [&] {
    const std::size_t at = o.begin(kStatistics);
    o.u64(stats_.message_count);
    o.u16(stats_.schema_count);
    o.u32(stats_.channel_count);
    o.u32(0);  // attachments
    o.u32(stats_.metadata_count);
    o.u32(stats_.chunk_count);
    o.u64(stats_.message_start_time);
    o.u64(stats_.message_end_time);
    o.u16_u64_map(stats_.channel_message_counts);
    o.end(at);
  });
  group(kMetadataIndex, [&] {
    for (const MetadataIndexEntry& e : m.metadata_indexes) {
      const std::size_t at = o.begin(kMetadataIndex);
      o.u64(e.offset);
      o.u64(e.length);
      o.str(e.name);
      o.end(at);
    }
  });
  group(kChunkIndex, [&] {
    for (const ChunkIndexEntry& e : m.chunk_indexes) {
      const std::size_t at = o.begin(kChunkIndex);
      o.u64(e.start_time);
      o.u64(e.end_time);
      o.u64(e.offset);
      o.u64(e.length);
      o.u16_u64_map(e.message_index_offsets);
      o.u64(e.message_index_length);
      o.str("zstd");
      o.u64(e.compressed_size);
      o.u64(e.uncompressed_size);
      o.end(at);
    }
  });
  const std::uint64_t summary_offset_start = position_;
  for (const auto& [op, start, length] : groups) {
    const std::size_t at = o.begin(kSummaryOffset);
    o.u8(op);
    o.u64(start);
    o.u64(length);
    o.end(at);
  }
  // The footer (20 bytes of content): the summary CRC covers the summary, the offsets and the
  // footer up to the CRC itself.
  o.u8(kFooter);
  o.u64(20);
  o.u64(summary_start);
  o.u64(summary_offset_start);
  emit(s);
  s.clear();
  o.u32(m.summary_crc);
  o.raw(kMagic);
  emit(s);
  s.clear();
}

}  // namespace trackgrasp::core
