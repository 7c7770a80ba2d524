// A sweep kept on disk as it runs, its resume, and its runs as `trackgrasp sim` commands
// (sweep.hpp: run_sweep_kept, read_sweep_plan, sweep_run_commands).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>
#include <sstream>

#include "sweep_records.hpp"
#include "trackgrasp/core/atomic_file.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/sweep.hpp"

namespace trackgrasp::sim {
namespace {

constexpr const char* kJournal = "journal.csv";

/// journal.csv: the header, then one row per run in the order the runs finished, each written
/// with one write(2) and fsynced before the next run is reported.
class Journal {
 public:
  Journal(const std::filesystem::path& file, bool append) : file_(file) {
    fd_ =
        ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC), 0644);
    if (fd_ < 0) fail("cannot open for writing");
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal() {
    if (fd_ >= 0) ::close(fd_);
  }
  void append(const std::string& text) {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("write failed");
      done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd_) != 0) fail("fsync failed");
  }

 private:
  [[noreturn]] void fail(const char* what) const {
    throw core::Error(file_.string(), "", std::string(what) + ": " + std::strerror(errno));
  }
  std::filesystem::path file_;
  int fd_ = -1;
};

std::string header_line(const SweepPlan& plan) {
  std::string h;
  for (const std::string& c : detail::results_header(plan)) h += (h.empty() ? "" : ",") + c;
  return h + '\n';
}

void write_plan(const SweepPlan& plan, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw core::Error(dir.string(), "--out", "a directory that can be created");
  nlohmann::ordered_json j = detail::plan_json(plan);
  j["provenance"] = detail::provenance_json(plan);
  j["planned_runs"] = nullptr;  // written by write_sweep when the sweep ends
  j["finished_runs"] = nullptr;
  j["interrupted"] = true;
  core::AtomicFile f(dir / "sweep.json");
  f.stream() << j.dump(2) << '\n';
  f.commit();
}

/// The runs of the journal in dir; a torn last line (no newline: killed mid-write) is cut off
/// the file. Rows must be runs of this shard, each once.
std::vector<SweepRecord> read_journal(const SweepPlan& plan, const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / kJournal;
  std::string text = detail::read_text(file);
  const std::size_t end = text.rfind('\n');
  if (end == std::string::npos) throw core::Error(file.string(), "line 1", "the journal's header");
  if (end + 1 != text.size()) {
    text.resize(end + 1);
    std::filesystem::resize_file(file, text.size());
  }
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (line + '\n' != header_line(plan))
    throw core::Error(file.string(), "line 1", "the sweep's results header");
  std::vector<SweepRecord> records;
  std::set<std::size_t> seen;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    const std::string where = "line " + std::to_string(line_no);
    SweepRecord r = detail::parse_record(core::split_csv_line(line), plan, file.string(), where);
    if (r.run >= plan.total_runs() ||
        r.run % std::size_t(plan.shard_count) != std::size_t(plan.shard_index))
      throw core::Error(file.string(), where + ", run", "a run of this sweep's shard");
    if (!seen.insert(r.run).second)
      throw core::Error(file.string(), where + ", run", "each run once");
    records.push_back(std::move(r));
  }
  return records;
}

/// A word for a POSIX shell: as is when it is safe, else in single quotes.
std::string shell_word(const std::string& w) {
  const bool safe = !w.empty() && w.find_first_not_of(
                                      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                      "0123456789_-.,/=:+@%") == std::string::npos;
  if (safe) return w;
  std::string q = "'";
  for (const char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

SweepPlan read_sweep_plan(const std::filesystem::path& dir) {
  const std::filesystem::path jf = dir / "sweep.json";
  const nlohmann::ordered_json j = detail::read_json(jf);
  SweepPlan plan = detail::plan_from_json(j, jf.string());
  plan.validate();
  const std::string why = detail::provenance_difference(
      j.value("provenance", nlohmann::ordered_json()), detail::provenance_json(plan));
  if (!why.empty())
    throw core::Error(jf.string(), "provenance",
                      "the build and scenario that started the sweep (" + why + ")");
  return plan;
}

SweepOutcome run_sweep_kept(const SweepPlan& plan, const std::filesystem::path& dir, int threads,
                            const std::function<void(std::size_t, std::size_t)>& progress,
                            const std::atomic<bool>* stop, bool resume,
                            const SweepWorkers& workers) {
  plan.validate();
  SweepContinuation c;
  if (resume) {
    c.finished = read_journal(plan, dir);
  } else {
    write_plan(plan, dir);
    Journal(dir / kJournal, false).append(header_line(plan));
  }
  Journal journal(dir / kJournal, true);
  c.on_finished = [&journal](const SweepRecord& r) {
    std::ostringstream row;
    detail::write_record(row, r);
    journal.append(row.str());
  };
  if (!workers.program.empty())
    return run_sweep_in_workers(plan, workers, dir / "sweep.json", threads, progress, stop, c);
  return run_sweep(plan, threads, progress, stop, c);
}

std::vector<std::string> sweep_run_commands(const SweepPlan& plan, const std::string& program,
                                            const std::string& out_prefix) {
  plan.validate();
  std::vector<std::string> lines;
  for (std::size_t run = std::size_t(plan.shard_index); run < plan.total_runs();
       run += std::size_t(plan.shard_count)) {
    const std::uint64_t seed = plan.first_seed + run % std::size_t(plan.seeds);
    std::string line = shell_word(program) + " sim --scenario " + shell_word(plan.scenario);
    for (const std::string& o :
         detail::overrides_of(plan, detail::cell_values(plan, run / std::size_t(plan.seeds)), seed))
      line += " --set " + shell_word(o);
    char name[32];
    std::snprintf(name, sizeof name, "run_%06zu", run);
    line += " --out " + shell_word((std::filesystem::path(out_prefix) / name).string());
    lines.push_back(line);
  }
  return lines;
}

}  // namespace trackgrasp::sim
