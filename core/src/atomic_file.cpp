#include "trackgrasp/core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "trackgrasp/core/error.hpp"

namespace trackgrasp::core {
namespace {

// fsync(2) of the file or directory at path; throws Error naming `target` on failure. A
// directory is opened read-only (O_DIRECTORY): fsync on it makes a rename in it durable.
void sync_path(const std::filesystem::path& path, bool directory,
               const std::filesystem::path& target) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (directory ? O_DIRECTORY : 0));
  if (fd < 0)
    throw Error(target.string(), "",
                "cannot open " + path.string() + " to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw Error(target.string(), "", "fsync failed: " + std::string(std::strerror(err)));
}

}  // namespace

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
  // The data on disk before the name points at it, and the new name on disk before commit()
  // returns: a power loss leaves the old file or the whole new one, never an empty one.
  sync_path(temp_, false, target_);
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) throw Error(target_.string(), "", "cannot rename into place: " + ec.message());
  committed_ = true;
  const std::filesystem::path dir = target_.has_parent_path() ? target_.parent_path() : ".";
  sync_path(dir, true, target_);
}

void write_file_atomically(const std::filesystem::path& target,
                           const std::vector<std::uint8_t>& bytes) {
  AtomicFile f(target);
  f.stream().write(reinterpret_cast<const char*>(bytes.data()),
                   static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

}  // namespace trackgrasp::core
