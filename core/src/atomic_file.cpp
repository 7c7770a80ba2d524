#include "trackgrasp/core/atomic_file.hpp"

#include <unistd.h>

#include <system_error>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  // The pid keeps two processes writing the same target from sharing a temporary.
  temp_ = target_;
  temp_ += ".tmp." + std::to_string(::getpid());
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw Error(target_.string(), "", "cannot open for writing");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temp_, ec);  // best effort: never throw from a destructor
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw Error(target_.string(), "", "write failed");
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) throw Error(target_.string(), "", "cannot rename into place: " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target,
                           const std::vector<std::uint8_t>& bytes) {
  AtomicFile f(target);
  f.stream().write(reinterpret_cast<const char*>(bytes.data()),
                   static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

}  // namespace trackgrasp::core
