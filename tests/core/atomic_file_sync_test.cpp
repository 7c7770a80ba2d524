// AtomicFile's durability (atomic_file.hpp): commit() fsyncs the temporary before the rename and
// the target's folder after it. The test binary interposes fsync(2) (core is a static library, so
// the call in atomic_file.cpp binds to the definition below), records what each call synced and
// whether the target existed at that moment, and forwards to the kernel.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <filesystem>
#include <string>

#include "support/test_support.hpp"
#include "trackgrasp/core/atomic_file.hpp"

namespace {

struct SyncRecord {
  std::array<char, 512> path{};
  bool directory = false;
  bool target_existed = false;
};
// Test-only state (the interposed fsync has no other way to report): armed by one test at a
// time, with the target whose existence each call records.
std::atomic<bool> g_recording{false};
std::array<SyncRecord, 16> g_records;
std::atomic<int> g_count{0};
std::string g_target;

}  // namespace

extern "C" int fsync(int fd) {
  if (g_recording.load()) {
    const int i = g_count.fetch_add(1);
    if (i < static_cast<int>(g_records.size())) {
      SyncRecord& r = g_records[static_cast<std::size_t>(i)];
      const std::string link = "/proc/self/fd/" + std::to_string(fd);
      const ssize_t n = ::readlink(link.c_str(), r.path.data(), r.path.size() - 1);
      r.path[static_cast<std::size_t>(n > 0 ? n : 0)] = '\0';
      struct stat st {};
      r.directory = ::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode);
      r.target_existed = std::filesystem::exists(g_target);
    }
  }
  return static_cast<int>(::syscall(SYS_fsync, fd));
}

namespace trackgrasp::core {
namespace {

TEST(AtomicFile, CommitSyncsTheDataBeforeTheRenameAndTheFolderAfterIt) {
  const auto dir = std::filesystem::canonical(testing::make_scratch_dir("atomic_sync"));
  const auto target = dir / "out.csv";
  g_target = target.string();
  g_count = 0;
  {
    AtomicFile f(target);
    f.stream() << "a,b\n1,2\n";
    g_recording = true;
    f.commit();
    g_recording = false;
  }
  ASSERT_EQ(g_count.load(), 2) << "one fsync of the data, one of the folder";
  const SyncRecord& data = g_records[0];
  const SyncRecord& folder = g_records[1];
  EXPECT_EQ(std::string(data.path.data()).rfind(target.string() + ".tmp.", 0), 0u)
      << data.path.data();
  EXPECT_FALSE(data.directory);
  EXPECT_FALSE(data.target_existed) << "the data is synced before the rename";
  EXPECT_EQ(std::string(folder.path.data()), dir.string());
  EXPECT_TRUE(folder.directory);
  EXPECT_TRUE(folder.target_existed) << "the folder is synced after the rename";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace trackgrasp::core
