#include "edgeflight/offline/eval_stack.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "edgeflight/controller/controller.hpp"
#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/type_model.hpp"
#include "edgeflight/mcap/mcap.hpp"
#include "edgeflight/offline/config_file.hpp"
#include "edgeflight/offline/flow_run.hpp"
#include "edgeflight/offline/metrics.hpp"

namespace edgeflight::offline {
namespace fs = std::filesystem;
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

// SIGINT/SIGTERM while the stack runs: stop the children (destructors), then fail.
struct InterruptGuard {
  struct sigaction old_int{}, old_term{};
  InterruptGuard() {
    g_interrupted = 0;
    struct sigaction sa{};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

std::string tail_of(const std::string& path) {
  std::ifstream f(path);
  std::string line, last;
  while (std::getline(f, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// One child: own process group, output to a log file, terminated by the parent's death too
// (PR_SET_PDEATHSIG) so a killed efctl leaves nothing behind.
class Child {
 public:
  Child(std::string name, std::vector<std::string> argv, std::string log) : name_(std::move(name)), log_(std::move(log)) {
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error(log_ + ": cannot open for writing");
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) {
      ::close(fd);
      throw std::runtime_error("cannot start " + name_ + ": fork failed");
    }
    if (pid_ == 0) {
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(fd);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() { stop(SIGTERM, 10.0); }

  bool running() {
    if (done_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) finish(st);
    return !done_;
  }
  // Sends `sig` and waits up to timeout_s, then SIGKILL. Returns the exit code (-signal).
  int stop(int sig, double timeout_s) {
    if (!running()) return code_;
    ::kill(-pid_, sig);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (running()) {
      ::kill(-pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      finish(st);
    }
    return code_;
  }
  int code() const { return code_; }
  std::string failure() const {
    const std::string last = tail_of(log_);
    return name_ + " " + (code_ == 127 ? std::string("could not be executed") : "exited with " + std::to_string(code_)) +
           (last.empty() ? std::string() : ": " + last) + " (EF_KEEP_STACK_RUN=1 keeps the logs)";
  }

 private:
  void finish(int st) {
    done_ = true;
    code_ = WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
  }
  std::string name_, log_;
  pid_t pid_ = -1;
  bool done_ = false;
  int code_ = 0;
};

std::string find_binary(const std::string& bin_dir, const std::string& name) {
  const fs::path p = fs::path(bin_dir) / name;
  if (::access(p.c_str(), X_OK) != 0) {
    throw std::runtime_error(name + " not found in " + bin_dir + " (set EF_BIN_DIR to the folder of the EdgeFlight programs)");
  }
  return p.string();
}

std::string default_bin_dir() {
  if (const char* env = std::getenv("EF_BIN_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path().string() : exe.parent_path().string();
}

// Removes the run's files unless EF_KEEP_STACK_RUN is set (then they are there to look at).
struct RunDir {
  fs::path path;
  ~RunDir() {
    if (std::getenv("EF_KEEP_STACK_RUN") != nullptr) return;
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

double number(const introspection::Value* v) {
  if (v == nullptr) return NAN;
  switch (v->kind) {
    case introspection::Value::Kind::kFloat: return v->f;
    case introspection::Value::Kind::kInt: return static_cast<double>(v->i);
    case introspection::Value::Kind::kUInt: return static_cast<double>(v->u);
    case introspection::Value::Kind::kBool: return v->b ? 1.0 : 0.0;
    default: return NAN;
  }
}

struct Estimate {
  std::uint64_t source_stamp_ns = 0;
  Eigen::Vector3d v_B;
};

std::vector<Estimate> read_velocities(const std::string& file) {
  mcap::Reader reader;
  std::string err;
  if (!reader.open(file, err)) throw std::runtime_error(file + ": " + err);
  const auto& registry = introspection::builtin_registry();
  std::vector<Estimate> out;
  reader.read([&](const mcap::MessageView& m) {
    if (m.channel == nullptr || m.schema == nullptr) return true;
    const std::string& topic = m.channel->topic;
    const std::string want = "control/velocity";
    if (topic.size() < want.size() || topic.compare(topic.size() - want.size(), want.size(), want) != 0) return true;
    const auto r = introspection::decode_cdr(registry, m.schema->name, m.data);
    if (!r.ok) return true;
    const introspection::Value* s = r.value.find("source_stamp_ns");
    if (s == nullptr || s->kind != introspection::Value::Kind::kUInt) return true;
    Estimate e{s->u, {}};
    for (int k = 0; k < 3; ++k) e.v_B[k] = number(r.value.find("v_B_m_s." + std::to_string(k)));
    if (e.v_B.allFinite()) out.push_back(e);
    return true;
  });
  return out;
}

// The player stamps frame k as start + round((t_k - t_first_event) * 1e9) with a start instant it
// does not publish: the one offset that puts the most estimates exactly (within 1 us, frames are
// milliseconds apart) on frame stamps is that start. Returns the frame index per estimate (-1: none).
std::vector<long> join_to_frames(const std::vector<double>& t_s, const std::vector<Estimate>& est) {
  std::vector<std::pair<std::int64_t, long>> keys;  // frame offset from frame 0 [ns], index
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (std::isfinite(t_s[i])) keys.emplace_back(std::llround((t_s[i] - t_s[0]) * 1e9), static_cast<long>(i));
  }
  std::sort(keys.begin(), keys.end());
  const auto lookup = [&](std::int64_t k) -> long {
    auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(k - 1000, -1L));
    return it != keys.end() && it->first <= k + 1000 ? it->second : -1;
  };
  std::vector<long> best(est.size(), -1);
  if (est.empty() || keys.empty()) return best;
  int best_hits = 0;
  const std::size_t candidates = std::min<std::size_t>(keys.size(), 200);
  for (std::size_t c = 0; c < candidates; ++c) {
    const std::int64_t start = static_cast<std::int64_t>(est.front().source_stamp_ns) - keys[c].first;
    std::vector<long> idx(est.size(), -1);
    int hits = 0;
    for (std::size_t j = 0; j < est.size(); ++j) {
      idx[j] = lookup(static_cast<std::int64_t>(est[j].source_stamp_ns) - start);
      hits += idx[j] >= 0;
    }
    if (hits > best_hits) {
      best_hits = hits;
      best = std::move(idx);
    }
  }
  return best;
}

}  // namespace

StackRun run_stack_take(const TakeResult& t, const EvalOptions& options, const StackOptions& stack) {
  const std::string bin = stack.bin_dir.empty() ? default_bin_dir() : stack.bin_dir;
  const std::string player_bin = find_binary(bin, "hw_bridge"), flow_bin = find_binary(bin, "edgeflow_service"),
                    ctl_bin = find_binary(bin, "controller_service"), rec_bin = find_binary(bin, "efctl");
  RunDir run{fs::temp_directory_path() / ("efctl-eval-stack-" + std::to_string(::getpid()) + "-" + t.name)};
  fs::create_directories(run.path);
  const auto file = [&](const char* name) { return (run.path / name).string(); };

  // The offline row's EdgeFlow: eval's configuration with the take's offset, no search hint from
  // the gyro, the core sized to the take's images (run_flow does the same).
  edgeflow::Config cfg = options.config;
  cfg.disparity_offset_px = t.disparity_offset_px;
  {
    dataset::Sequence seq;
    std::string err;
    int w = 0, h = 0;
    if (!dataset::open_sequence(t.dir, options.sequence, seq, err) || !sequence_image_size(seq, w, h, err)) {
      throw std::runtime_error(err);
    }
    cfg.max_width = std::max(cfg.max_width, w);
    cfg.max_height = std::max(cfg.max_height, h);
  }
  {
    std::ofstream f(file("edgeflow.yaml"));
    f << "node:\n  use_gyro: false\n" << config_yaml(cfg);
    if (!f) throw std::runtime_error(file("edgeflow.yaml") + ": write failed");
  }
  const std::string dom = std::to_string(stack.domain);
  const std::string mcap_file = file("stack.mcap");

  InterruptGuard guard;
  // Declared in start order: destroyed (stopped) in reverse on every way out.
  Child rec("efctl record", {rec_bin, "record", "-o", mcap_file, "--topics", "control/velocity", "--domain", dom},
            file("record.log"));
  std::vector<std::string> ctl_args{ctl_bin, "--domain", dom};
  if (!stack.controller_config.empty()) {
    ctl_args.push_back("--config");
    ctl_args.push_back(stack.controller_config);
  }
  Child ctl("controller_service", ctl_args, file("controller_service.log"));
  Child flow("edgeflow_service", {flow_bin, "--domain", dom, "--config", file("edgeflow.yaml")}, file("edgeflow_service.log"));
  // The player waits for edgeflow_service's frame reader, then 1 s more for the rest to match.
  Child player("hw_bridge dataset",
               {player_bin, "dataset", t.dir, "--domain", dom, "--rate", std::to_string(stack.rate), "--wait-subscribers", "1",
                "--wait-timeout", "30"},
               file("hw_bridge.log"));
  const auto check = [&](Child& c) {
    if (!c.running()) throw std::runtime_error(t.name + ": " + c.failure());
  };
  while (player.running()) {
    if (g_interrupted) throw std::runtime_error("interrupted");
    check(rec);
    check(ctl);
    check(flow);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (player.code() != 0) throw std::runtime_error(t.name + ": " + player.failure());
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the last frames through both services
  check(rec);
  check(ctl);
  check(flow);
  for (Child* c : {&flow, &ctl}) {
    if (c->stop(SIGTERM, 20.0) != 0) throw std::runtime_error(t.name + ": " + c->failure());
  }
  if (rec.stop(SIGINT, 20.0) != 0) throw std::runtime_error(t.name + ": " + rec.failure());

  const std::vector<Estimate> est = read_velocities(mcap_file);
  if (est.empty()) throw std::runtime_error(t.name + ": no control/velocity was recorded (EF_KEEP_STACK_RUN=1 keeps the logs)");
  const std::vector<long> idx = join_to_frames(t.t_s, est);

  StackRun out;
  out.published = static_cast<int>(est.size());
  const std::size_t n = t.t_s.size();
  MethodResult& m = out.velocity;
  m.name = "stack (controller, live DDS)";
  m.vx.assign(n, 0.0);
  m.vy.assign(n, 0.0);
  m.valid.assign(n, 0);
  const controller::Controller ctl_model(options.filtered.controller);  // its camera mount, as run_filtered
  const Eigen::Matrix3d R_CB = ctl_model.camera().R_BC().transpose();
  for (std::size_t j = 0; j < est.size(); ++j) {
    if (idx[j] < 0) continue;
    const auto i = static_cast<std::size_t>(idx[j]);
    const Eigen::Vector3d v_C = R_CB * est[j].v_B;
    m.vx[i] = v_C.x();
    m.vy[i] = v_C.y();
    m.valid[i] = 1;
    ++out.matched;
  }
  m.frames_valid = out.matched;
  std::vector<double> ex, ey, gx, gy;
  for (std::size_t i = 0; i < n; ++i) {
    if (!t.common[i]) continue;
    if (!m.valid[i]) {
      ++out.missing_common;
      continue;
    }
    ex.push_back(m.vx[i]);
    ey.push_back(m.vy[i]);
    gx.push_back(t.gt_x[i]);
    gy.push_back(t.gt_y[i]);
  }
  if (ex.empty()) throw std::runtime_error(t.name + ": no recorded estimate falls on a scored frame");
  m.metrics.mse_x = mse(ex, gx);
  m.metrics.mse_y = mse(ey, gy);
  m.metrics.nmxm_x = nmxm(ex, gx);
  m.metrics.nmxm_y = nmxm(ey, gy);
  return out;
}

AxisMetrics pooled_stack_metrics(const std::vector<TakeResult>& takes, const std::vector<StackRun>& runs) {
  std::vector<TakeResult> scored;
  for (std::size_t k = 0; k < takes.size() && k < runs.size(); ++k) {
    TakeResult t;
    t.gt_x = takes[k].gt_x;
    t.gt_y = takes[k].gt_y;
    t.common = takes[k].common;
    for (std::size_t i = 0; i < t.common.size(); ++i) t.common[i] = t.common[i] && runs[k].velocity.valid[i];
    t.edgeflow_filtered = runs[k].velocity;
    scored.push_back(std::move(t));
  }
  return pooled_metrics(scored, &TakeResult::edgeflow_filtered);
}

}  // namespace edgeflight::offline
