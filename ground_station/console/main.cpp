// ground_station: the operator's console (ncurses), or with --headless one telemetry line per
// vehicle per second; --script runs a timed list of commands and references (see script.hpp).
#include <CLI/CLI.hpp>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <optional>

#include "edgeflight/console/console.hpp"
#include "edgeflight/console/render.hpp"
#include "edgeflight/console/script.hpp"
#include "edgeflight/console_node/console_node.hpp"
#include "edgeflight/runtime/app.hpp"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/runtime/node.hpp"
#include "src/screen.hpp"

namespace runtime = edgeflight::runtime;
namespace con = edgeflight::console;

namespace {

struct Options {
  runtime::CommonOptions common;
  std::string script;
  bool headless = false;
  bool check = false;
  double linger_s = 1.0;
  double ttl_s = 0.0;  // 0: keep the configured default
};

// Defaults live in the config structs (their visit() declares the keys); --config overrides
// them, --ttl overrides operator.ttl_s. Returns nothing after --print-config (exit 0).
std::optional<con::ConsoleConfig> load_config(const Options& o) {
  con::ConsoleConfig c;
  c.vehicle = o.common.vehicle;
  if (runtime::configure<con::ConsoleConfig>(o.common, c, [&](con::ConsoleConfig& k) {
        if (o.ttl_s > 0) k.op.ttl_s = o.ttl_s;
      })) {
    return std::nullopt;
  }
  c.validate();
  return c;
}

con::ScriptLimits limits_of(const con::ConsoleConfig& c) {
  con::ScriptLimits l;
  l.max_vx_m_s = c.op.max_vx_m_s;
  l.max_vy_m_s = c.op.max_vy_m_s;
  return l;
}

int check_script(const Options& o, const con::ConsoleConfig& cfg) {
  const con::Script s = con::load_script(o.script, limits_of(cfg));
  std::printf("%s: %zu steps, %.1f s%s%s\n", o.script.c_str(), s.steps.size(), s.duration_s(),
              s.name.empty() ? "" : ", ", s.name.c_str());
  for (const auto& step : s.steps) std::printf("  %s\n", con::describe(step).c_str());
  return 0;
}

int run(const Options& o) {
  const std::optional<con::ConsoleConfig> loaded = load_config(o);
  if (!loaded) return 0;
  const con::ConsoleConfig& cfg = *loaded;
  if (o.check) return check_script(o, cfg);
  std::optional<con::Script> script;
  if (!o.script.empty()) script = con::load_script(o.script, limits_of(cfg));  // errors before the screen

  // With the screen, log lines would scribble over it: keep them in a ring and show the newest.
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> ring;
  if (!o.headless) {
    ring = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(8);
    auto logger = std::make_shared<spdlog::logger>("ground_console", ring);
    logger->set_level(spdlog::default_logger()->level());
    logger->set_pattern("%H:%M:%S %l %v");
    spdlog::set_default_logger(logger);
  }

  runtime::Node node(runtime::node_options(o.common, "ground_console"));
  const std::uint64_t start_ns = runtime::monotonic_ns();
  con::Console console(cfg, start_ns);
  // Unique per console instance (host and pid): the vehicle obeys one issuer at a time.
  char host[64] = {0};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  const std::string identity = "ground_console@" + std::string(host) + ":" + std::to_string(getpid());
  console.set_identity(identity);
  con::ConsoleNode dds(node, console, identity);
  if (script) console.set_script(std::move(*script));
  node.set_state(runtime::NodeState::kActive);

  std::unique_ptr<con::Screen> screen;
  if (!o.headless) screen = std::make_unique<con::Screen>();

  int exit_code = 0;
  bool finished = false;
  std::uint64_t done_ns = 0;  // headless script: when it ended
  std::uint64_t next_draw_ns = 0;
  con::Outbox out;
  auto finish = [&](int code) {
    exit_code = code;
    finished = true;
    out.clear();
    console.shutdown(out);
    dds.publish(out);
    node.request_stop();
  };
  auto header = [&] {
    std::string h = "domain " + std::to_string(o.common.domain_id) + "  selected " + console.selected();
    if (console.script() != nullptr) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "  script %s t=%.1f/%.1f s step %zu/%zu",
                    std::string(con::to_string(console.script_state())).c_str(),
                    console.script_time_s(runtime::monotonic_ns()), console.script()->script().duration_s(),
                    console.script()->next_index(), console.script()->script().steps.size());
      h += buf;
    }
    return h;
  };

  // 50 Hz: keys, script, commands, references. The screen redraws at 5 Hz or after a key.
  node.executor().add_timer(20'000'000, [&] {
    const std::uint64_t now = runtime::monotonic_ns();
    bool pressed = false;
    if (screen) {
      for (int k : screen->read_keys()) {
        console.handle_key(k, now);
        pressed = true;
      }
    }
    dds.update_matched();
    out.clear();
    console.tick(now, out);
    dds.publish(out);
    const auto events = console.take_events();
    if (o.headless) {
      for (const auto& e : events) std::printf("event %s\n", e.c_str());
      if (!events.empty()) std::fflush(stdout);
    } else {
      for (const auto& e : events) spdlog::debug("{}", e);
    }
    if (console.quit_requested()) {
      finish(0);
      return;
    }
    if (o.headless && console.script() != nullptr) {
      const auto st = console.script_state();
      if (st == con::ScriptState::kFailed || st == con::ScriptState::kAborted) {
        finish(3);
        return;
      }
      if (st == con::ScriptState::kDone) {
        if (done_ns == 0) done_ns = now;
        if (static_cast<double>(now - done_ns) * 1e-9 >= o.linger_s) {
          finish(0);
          return;
        }
      }
    }
    if (screen && (pressed || now >= next_draw_ns)) {
      std::string log;
      if (ring) {
        const auto lines = ring->last_formatted(1);
        if (!lines.empty()) log = lines.back();
        while (!log.empty() && (log.back() == '\n' || log.back() == '\r')) log.pop_back();
      }
      screen->draw(console, now, header(), log);
      next_draw_ns = now + 200'000'000;
    }
  });
  if (o.headless) {
    node.executor().add_timer(1'000'000'000, [&] {
      const std::uint64_t now = runtime::monotonic_ns();
      const double t = static_cast<double>(now - start_ns) * 1e-9;
      for (const con::VehicleState* v : console.fleet().vehicles()) {
        std::printf("t=%.1f %s\n", t, con::telemetry_line(console, *v, now).c_str());
      }
      std::fflush(stdout);
    });
  }
  node.spin();
  if (!finished) {
    // Stopped by SIGINT/SIGTERM: leave the vehicles with a zero reference, then let it lapse.
    out.clear();
    console.shutdown(out);
    dds.publish(out);
  }
  screen.reset();
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ground_console: EdgeFlight operator console (ncurses), headless telemetry, flight scripts"};
  Options o;
  runtime::add_common_options(app, o.common);
  app.add_option("--script", o.script, "run a flight script (YAML: timed commands and velocity references)")
      ->check(CLI::ExistingFile);
  app.add_flag("--headless", o.headless, "no screen: print one telemetry line per vehicle per second");
  auto* script_opt = app.get_option("--script");
  app.add_flag("--check", o.check, "only validate --script and print its steps")->needs(script_opt);
  app.add_option("--linger", o.linger_s, "headless script: seconds to stay after the last step")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--ttl", o.ttl_s, "time-to-live of velocity references [s] (default: operator.ttl_s = 0.5)")
      ->check(CLI::Range(0.0, 10.0));
  return runtime::run_main("ground_console", argc, argv, app, o.common, [&] { return run(o); });
}
