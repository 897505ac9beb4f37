// The fork pool: worker processes forked from the manager after it has read the formulation and
// catalogue and built the problem, so each starts with them (copy-on-write) and re-solves per
// case. One stream socket per worker: the manager writes a case id (8 bytes), the worker answers
// with the record (4-byte length, then the JSON text). A worker that dies (a crash in a solver)
// or overruns the hard time limit is replaced and its case recorded as failed or limit.
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <deque>

#include <fmt/format.h>

#include "batch/batch.hpp"

namespace heliodrone::batch {
namespace {

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

[[noreturn]] void worker_main(int fd, pid_t parent, CaseRunner& runner) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the manager (SIGKILL, power off)
  if (getppid() != parent) _exit(0);
  // Ctrl-C and a group-wide SIGTERM are the manager's to act on: it lets running cases finish.
  signal(SIGINT, SIG_IGN);
  signal(SIGTERM, SIG_IGN);
  if (fd != 3) {
    dup2(fd, 3);
    ::close(fd);
  }
  close_range(4, ~0U, 0);  // the ledger and the other workers' sockets are the manager's
  for (;;) {
    std::uint64_t id = 0;
    if (!read_all(3, &id, sizeof id)) _exit(0);
    const std::string text = runner.run(static_cast<std::size_t>(id)).dump();
    const auto n = static_cast<std::uint32_t>(text.size());
    if (!write_all(3, &n, sizeof n) || !write_all(3, text.data(), text.size())) _exit(0);
  }
}

std::string describe(int status) {
  if (WIFSIGNALED(status)) return fmt::format("ended by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  if (WIFEXITED(status)) return fmt::format("exited with status {}", WEXITSTATUS(status));
  return "ended";
}

class ForkPool final : public Workers {
 public:
  ForkPool(CaseRunner& runner, int n) : runner_(runner), slots_(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) spawn(i);
  }
  ~ForkPool() override { close(); }

  int count() const override { return static_cast<int>(slots_.size()); }

  void send(int w, std::size_t case_id) override {
    auto& s = slots_[static_cast<std::size_t>(w)];
    s.case_id = case_id;
    s.busy = true;
    const std::uint64_t id = case_id;
    if (write_all(s.fd, &id, sizeof id)) return;
    // The worker died while idle (killed from outside): replace it and hand the case over again.
    ::close(s.fd);
    s.fd = -1;
    reap(s);
    spawn(w);
    s.case_id = case_id;
    s.busy = true;
    if (!write_all(s.fd, &id, sizeof id)) died(w);  // reported by the next wait()
  }

  std::optional<Event> wait(double timeout_s) override {
    if (!ready_.empty()) return pop();
    std::vector<pollfd> fds;
    std::vector<int> who;
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i].busy) {
        fds.push_back({slots_[i].fd, POLLIN, 0});
        who.push_back(static_cast<int>(i));
      }
    }
    if (fds.empty()) return std::nullopt;
    const int rc = ::poll(fds.data(), fds.size(), static_cast<int>(timeout_s * 1000));
    if (rc <= 0) return std::nullopt;  // timeout, or a signal: the caller polls its stop flag
    for (std::size_t k = 0; k < fds.size(); ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const int w = who[k];
      auto& s = slots_[static_cast<std::size_t>(w)];
      std::uint32_t n = 0;
      std::string text;
      if (read_all(s.fd, &n, sizeof n)) {
        text.resize(n);
        if (read_all(s.fd, text.data(), n)) {
          s.busy = false;
          ready_.push_back({w, std::move(text), ""});
          continue;
        }
      }
      died(w);
    }
    if (ready_.empty()) return std::nullopt;
    return pop();
  }

  bool stop_overrunning(int w) override {
    auto& s = slots_[static_cast<std::size_t>(w)];
    if (!s.busy) return false;
    ::kill(s.pid, SIGKILL);
    reap(s);
    s.busy = false;
    spawn(w);
    return true;
  }

  void close() override {
    for (auto& s : slots_) {
      if (s.fd >= 0) {
        ::close(s.fd);  // the worker reads end-of-file and exits
        s.fd = -1;
      }
    }
    for (auto& s : slots_) reap(s);
  }

 private:
  struct Slot {
    pid_t pid = -1;
    int fd = -1;
    bool busy = false;
    std::size_t case_id = 0;
  };

  void spawn(int w) {
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
      throw HeliodroneError(
          Error{ErrorCode::kIo, fmt::format("cannot make a worker's socket: {}", std::strerror(errno)), {}});
    }
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) {
      ::close(sv[0]);
      ::close(sv[1]);
      throw HeliodroneError(
          Error{ErrorCode::kIo, fmt::format("cannot start a worker process: {}", std::strerror(errno)), {}});
    }
    if (pid == 0) {
      ::close(sv[0]);
      worker_main(sv[1], parent, runner_);
    }
    ::close(sv[1]);
    auto& s = slots_[static_cast<std::size_t>(w)];
    s.pid = pid;
    s.fd = sv[0];
    s.busy = false;
  }

  void reap(Slot& s) {
    if (s.pid <= 0) return;
    int status = 0;
    while (waitpid(s.pid, &status, 0) < 0 && errno == EINTR) {
    }
    last_status_ = status;
    s.pid = -1;
  }

  void died(int w) {
    auto& s = slots_[static_cast<std::size_t>(w)];
    ::close(s.fd);
    s.fd = -1;
    reap(s);
    const std::string why =
        fmt::format("the worker process {} while solving case {}", describe(last_status_), s.case_id);
    s.busy = false;
    ready_.push_back({w, "", why});
    spawn(w);
  }

  Event pop() {
    Event e = std::move(ready_.front());
    ready_.pop_front();
    return e;
  }

  CaseRunner& runner_;
  std::vector<Slot> slots_;
  std::deque<Event> ready_;
  int last_status_ = 0;
};

}  // namespace

std::unique_ptr<Workers> fork_workers(CaseRunner& runner, int n) { return std::make_unique<ForkPool>(runner, n); }

}  // namespace heliodrone::batch
