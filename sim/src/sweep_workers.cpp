// A sweep's runs in worker processes (sweep.hpp: run_sweep_in_workers, run_sweep_worker).
//
// The master starts `program sweep-worker --plan FILE` (posix_spawn, an argument vector, no
// shell) once per slot, each in its own process group (a terminal's Ctrl-C reaches only the
// master, which stops them in order), writes run numbers to a worker's stdin one line at a
// time and reads back one results row per run from its stdout. A worker that dies (a crash, an
// abort) or whose run outlives the timeout (killed) costs that run only: it is recorded as a
// failure with the reason, and a fresh worker takes the slot. Once a stop was requested, a
// worker that dies (a batch system signals every process of the job) leaves its run undone,
// for --resume.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <deque>
#include <set>
#include <sstream>
#include <thread>

#include "sweep_records.hpp"
#include "trackgrasp/core/csv.hpp"
#include "trackgrasp/core/error.hpp"
#include "trackgrasp/sim/sweep.hpp"

extern char** environ;

namespace trackgrasp::sim {
namespace {

using Clock = std::chrono::steady_clock;

struct Worker {
  pid_t pid = -1;
  int to = -1, from = -1;  // its stdin (we write), its stdout (we read)
  std::string buffer;
  std::deque<std::size_t> runs;  // sent, in order; the first is running (kAhead at most)
  Clock::time_point started;     // when the first began
};

// Runs sent to a worker ahead of its answers: the next one is waiting in its stdin while the
// master journals (fsyncs) the last, so that the worker never idles on the master.
constexpr std::size_t kAhead = 2;

Worker spawn_worker(const std::string& program, const std::filesystem::path& plan_file) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
    throw core::Error("sweep", "workers", std::string("pipes: ") + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in[0], 0);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  const std::string plan = plan_file.string();
  std::vector<char*> argv = {const_cast<char*>(program.c_str()), const_cast<char*>("sweep-worker"),
                             const_cast<char*>("--plan"), const_cast<char*>(plan.c_str()), nullptr};
  Worker w;
  const int rc = ::posix_spawn(&w.pid, program.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  ::close(in[0]);
  ::close(out[1]);
  if (rc != 0) {
    ::close(in[1]);
    ::close(out[0]);
    throw core::Error(program, "sweep-worker",
                      std::string("a worker process: ") + std::strerror(rc));
  }
  w.to = in[1];
  w.from = out[0];
  return w;
}

/// Closes the worker's pipes and reaps it; its wait status.
int reap(Worker& w, bool kill_first) {
  if (kill_first) ::kill(w.pid, SIGKILL);
  if (w.to >= 0) ::close(w.to);
  if (w.from >= 0) ::close(w.from);
  w.to = w.from = -1;
  int status = 0;
  while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

std::string death_reason(int status) {
  if (WIFSIGNALED(status))
    return "worker process killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "worker process exited with status " + std::to_string(WEXITSTATUS(status)) +
         " before it finished the run";
}

void send_run(Worker& w, std::size_t run) {
  const std::string line = std::to_string(run) + "\n";
  const ::sighandler_t old = std::signal(SIGPIPE, SIG_IGN);
  (void)!::write(w.to, line.data(), line.size());  // a dead worker shows as EOF on its stdout
  std::signal(SIGPIPE, old);
  if (w.runs.empty()) w.started = Clock::now();
  w.runs.push_back(run);
}

/// The master's side: the queue of runs, the slots, the outcome.
class Pool {
 public:
  Pool(const SweepPlan& plan, const SweepWorkers& opt, std::filesystem::path plan_file, int slots,
       const std::function<void(std::size_t, std::size_t)>& progress, const std::atomic<bool>* stop,
       const SweepContinuation& continuation)
      : plan_(plan),
        opt_(opt),
        plan_file_(std::move(plan_file)),
        progress_(progress),
        stop_(stop),
        continuation_(continuation) {
    slots_ =
        slots > 0 ? slots : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::set<std::size_t> have;
    for (const SweepRecord& r : continuation.finished) have.insert(r.run);
    for (std::size_t r = std::size_t(plan.shard_index); r < plan.total_runs();
         r += std::size_t(plan.shard_count), ++out_.planned)
      if (!have.count(r)) queue_.push_back(r);
    out_.records = continuation.finished;
  }
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;
  ~Pool() {
    for (Worker& w : workers_)
      if (w.pid >= 0) reap(w, false);  // stdin closed: the worker exits
  }

  /// Until no run is in flight (the queue empty, or stopping).
  SweepOutcome run() {
    const auto wall0 = Clock::now();
    while (fill_slots(), wait_for_rows()) {
    }
    std::sort(out_.records.begin(), out_.records.end(),
              [](const SweepRecord& a, const SweepRecord& b) { return a.run < b.run; });
    for (const SweepRecord& r : out_.records) out_.sim_s += r.sim_s;
    out_.interrupted = out_.records.size() < out_.planned;
    out_.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
    return std::move(out_);
  }

 private:
  bool stopping() const { return stop_ && stop_->load(); }

  void finish(SweepRecord r) {
    if (continuation_.on_finished) continuation_.on_finished(r);
    out_.records.push_back(std::move(r));
    if (progress_) progress_(out_.records.size(), out_.planned);
  }

  /// Every slot a live worker (a fresh one where one died) with kAhead runs sent.
  void fill_slots() {
    for (std::size_t i = 0; i < workers_.size() || int(workers_.size()) < slots_; ++i) {
      if (queue_.empty() || stopping()) return;
      if (i == workers_.size()) workers_.push_back(spawn_worker(opt_.program, plan_file_));
      Worker& w = workers_[i];
      if (w.pid < 0) w = spawn_worker(opt_.program, plan_file_);
      while (w.runs.size() < kAhead && !queue_.empty()) {
        send_run(w, queue_.front());
        queue_.pop_front();
      }
    }
  }

  /// Waits up to 0.1 s for rows; false when nothing is in flight.
  bool wait_for_rows() {
    std::vector<pollfd> fds;
    std::vector<std::size_t> which;
    for (std::size_t i = 0; i < workers_.size(); ++i)
      if (!workers_[i].runs.empty()) {
        fds.push_back({workers_[i].from, POLLIN, 0});
        which.push_back(i);
      }
    if (fds.empty()) return false;
    ::poll(fds.data(), fds.size(), 100);
    for (std::size_t k = 0; k < fds.size(); ++k) serve(workers_[which[k]], fds[k].revents);
    return true;
  }

  /// A worker lost (timed out or dead): its first run is recorded (unless `recorded` is false
  /// or the sweep is stopping), the ones sent after it go back to the queue.
  void lose(Worker& w, const std::string& why, bool recorded) {
    w.pid = -1;
    if (recorded && !stopping()) finish(failed_record(plan_, w.runs.front(), why));
    for (std::size_t j = w.runs.size(); j-- > 1;) queue_.push_front(w.runs[j]);
    w.runs.clear();
    w.buffer.clear();
  }

  void serve(Worker& w, short revents) {
    const double age = std::chrono::duration<double>(Clock::now() - w.started).count();
    if (opt_.run_timeout_s > 0 && age > opt_.run_timeout_s && !(revents & POLLIN)) {
      reap(w, true);
      char why[96];
      std::snprintf(why, sizeof why, "timed out after %.0f s: worker process killed",
                    opt_.run_timeout_s);
      lose(w, why, true);
      return;
    }
    if (!(revents & (POLLIN | POLLHUP | POLLERR))) return;
    char buf[4096];
    const ssize_t n = ::read(w.from, buf, sizeof buf);
    if (n < 0 && errno == EINTR) return;
    if (n <= 0) {
      // EOF: the worker died. Killed by SIGINT or SIGTERM it was stopped from outside (a batch
      // system signals every process of the job), not failed: its run is left for --resume.
      const int status = reap(w, false);
      const bool stopped =
          WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM);
      lose(w, death_reason(status), !stopped);
      return;
    }
    w.buffer.append(buf, static_cast<std::size_t>(n));
    // Every complete row (two may come in one read: no more data need follow them).
    for (std::size_t nl; !w.runs.empty() && (nl = w.buffer.find('\n')) != std::string::npos;) {
      SweepRecord r = detail::parse_record(core::split_csv_line(w.buffer.substr(0, nl)), plan_,
                                           "sweep-worker", "run " + std::to_string(w.runs.front()));
      w.buffer.erase(0, nl + 1);
      w.runs.pop_front();
      w.started = Clock::now();
      finish(std::move(r));
    }
    if (stopping() && !w.runs.empty()) {  // do not start the run sent ahead
      reap(w, true);
      lose(w, "", false);
    }
  }

  const SweepPlan& plan_;
  const SweepWorkers& opt_;
  std::filesystem::path plan_file_;
  const std::function<void(std::size_t, std::size_t)>& progress_;
  const std::atomic<bool>* stop_;
  const SweepContinuation& continuation_;
  int slots_ = 1;
  std::deque<std::size_t> queue_;
  std::vector<Worker> workers_;
  SweepOutcome out_;
};

}  // namespace

SweepOutcome run_sweep_in_workers(const SweepPlan& plan, const SweepWorkers& workers,
                                  const std::filesystem::path& plan_file, int slots,
                                  const std::function<void(std::size_t, std::size_t)>& progress,
                                  const std::atomic<bool>* stop,
                                  const SweepContinuation& continuation) {
  plan.validate();
  return Pool(plan, workers, plan_file, slots, progress, stop, continuation).run();
}

int run_sweep_worker(const std::filesystem::path& plan_file, std::istream& in, std::ostream& out) {
  const SweepPlan plan = detail::plan_from_json(detail::read_json(plan_file), plan_file.string());
  // Test hooks (tests/apps/sweep_cli_test.cpp): this run aborts its worker, as a crash would;
  // that one hangs it, as a deadlock would.
  const char* abort_run = std::getenv("TRACKGRASP_TEST_ABORT_RUN");
  const char* hang_run = std::getenv("TRACKGRASP_TEST_HANG_RUN");
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t run = std::stoull(line);
    if (run >= plan.total_runs()) throw core::Error("sweep-worker", line, "a run of the plan");
    if (abort_run && std::to_string(run) == abort_run) std::abort();
    while (hang_run && std::to_string(run) == hang_run) ::pause();
    detail::write_record(out, run_sweep_run(plan, run));
    out.flush();
  }
  return 0;
}

}  // namespace trackgrasp::sim
