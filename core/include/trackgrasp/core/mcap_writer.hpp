#pragma once
// An MCAP file writer (the published MCAP format specification, major version 0: mcap.dev/spec),
// written from the specification alone: a container of timestamped messages on channels, each
// channel with a schema, that Foxglove and the `mcap` tools open and index.
//
// Usage:
//     core::McapWriter w("run.mcap");                 // opens run.mcap.tmp.<pid>
//     const std::uint16_t s = w.add_schema("foxglove.RawImage", "jsonschema", schema_json);
//     const std::uint16_t c = w.add_channel(s, "/camera_0/image", "json");
//     w.write(c, t_ns, t_ns, message_bytes);  // log_time ≥ every earlier one on any channel
//     w.finish();                              // summary, footer; fsync and rename into place
// Without finish() (an exception, an early return) the temporary is removed and the target is
// left as it was (core::AtomicFile).
//
// The file (every integer little-endian, every record <opcode u8><length u64><content>):
//     magic  Header(profile, library)
//     Metadata records, each where add_metadata was called (it closes the open chunk)
//     { Chunk(zstd: Schema, Channel and Message records)  Message Index per channel in it }…
//     Data End(CRC-32 of every byte before it, magic included)
//     summary: Schema… Channel… Statistics Metadata Index… Chunk Index…
//     Summary Offset per group   Footer(summary start, summary offset start, summary CRC)  magic
// A chunk is closed once its uncompressed records reach Options::chunk_size_bytes (and at
// finish). Schema and Channel records go into the chunk that is open when they are added, so a
// streaming reader meets them before their messages; the summary repeats them for an indexed one.
//
// Deterministic: the bytes depend only on the calls made and on the zstd library's version (no
// clock, no host name). Not thread-safe. Allocation: a message copies into the open chunk's
// buffer and appends one index entry; buffers keep their capacity from chunk to chunk, so after
// the first chunks a message allocates nothing (the chunk index grows by one entry per chunk).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace trackgrasp::core {

/// MCAP's CRC-32 (IEEE 802.3, the zlib one: reflected polynomial 0xEDB88320, initial value and
/// final xor 0xFFFFFFFF). Incremental: crc32(b, crc32(a)) == crc32(a ++ b); crc32({}) == 0.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

/// What the Statistics record of the summary says (the spec's field names).
struct McapStatistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time = 0, message_end_time = 0;     // ns; 0 with no message
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;  // every channel, 0 included
};

class McapWriter {
 public:
  struct Options {
    std::string profile;                     // the Header's profile: "" (none of the well-known)
    std::string library = "trackgrasp";      // the Header's library: keep it free of host details
    std::size_t chunk_size_bytes = 1 << 20;  // uncompressed records per chunk, [1 KiB, 1 GiB]
    int zstd_level = 3;                      // [1, 19]: zstd's default trades speed for size
  };

  /// Opens the temporary beside `target`. Throws Error(target, "", …) when it cannot be created
  /// and Error("mcap", field, …) for options out of range.
  explicit McapWriter(std::filesystem::path target, Options options);
  explicit McapWriter(std::filesystem::path target) : McapWriter(std::move(target), Options{}) {}
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  ~McapWriter();

  /// A schema (ids from 1); `encoding` e.g. "jsonschema", `data` its text.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  /// A channel (ids from 1) on a schema from add_schema (0: none); `message_encoding` e.g.
  /// "json". Throws Error("mcap", "schema_id", …) for an unknown schema.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// A Metadata record (name and key-value pairs), outside the chunks: the open chunk is closed.
  void add_metadata(std::string_view name, const std::map<std::string, std::string>& metadata);
  /// One message; its sequence number is the channel's count of earlier messages. Throws
  /// Error("mcap", …) for an unknown channel, a log_time earlier than the last one written, or a
  /// call after finish().
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::span<const std::uint8_t> data);
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data) {
    write(channel_id, log_time_ns, log_time_ns,
          {reinterpret_cast<const std::uint8_t*>(data.data()), data.size()});
  }
  /// Closes the last chunk, writes Data End, the summary, the summary offsets, the footer and
  /// the magic, then commits the file (fsync, rename). Throws Error(target, …) on I/O failure.
  void finish();

  const McapStatistics& statistics() const { return stats_; }
  /// Bytes written to the file so far (all of it after finish()).
  std::uint64_t bytes_written() const { return position_; }

 private:
  struct Impl;
  void close_chunk();
  void write_summary();
  /// Appends to the file, updating the position and the running CRCs.
  void emit(std::span<const std::uint8_t> bytes);
  std::unique_ptr<Impl> impl_;
  McapStatistics stats_;
  std::uint64_t position_ = 0;
};

}  // namespace trackgrasp::core
