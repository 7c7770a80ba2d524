#pragma once
// Output files that are either complete or absent.
//
// Usage:
//     AtomicFile out("run/centroids.csv");   // opens "run/centroids.csv.tmp.<pid>"
//     out.stream() << "cycle_out,...\n";
//     out.commit();                           // flush, fsync, rename, fsync the folder
// If `commit()` is never reached (an exception, an early return) the destructor removes the
// temporary, so a failed run leaves no half-written file behind (brief: "Nothing is lost").
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace trackgrasp::core {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  std::ostream& stream() { return out_; }
  /// Flushes and closes the temporary, fsyncs it, renames it onto the target and fsyncs the
  /// target's folder, so the file survives a power loss once commit() returns. Throws Error on
  /// I/O failure (the temporary is then removed; the target keeps its old content, if any).
  void commit();
  const std::filesystem::path& target() const { return target_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `bytes` to `target` atomically (temporary + rename). Throws Error on failure.
void write_file_atomically(const std::filesystem::path& target,
                           const std::vector<std::uint8_t>& bytes);

}  // namespace trackgrasp::core
