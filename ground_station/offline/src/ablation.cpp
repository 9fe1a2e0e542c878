#include "edgeflight/offline/ablation.hpp"

#include <cstdio>
#include <sstream>

#include "edgeflight/offline/paper_method.hpp"

namespace edgeflight::offline {

const std::vector<Addition>& additions() {
  using edgeflow::Config;
  static const std::vector<Addition> list = {
      {"horizon rule", [](const Config& f, Config& t) { t.cross_axis_fraction = f.cross_axis_fraction; },
       [](const Config& c) { return c.cross_axis_fraction > 0.f; }, [](Config& c) { c.cross_axis_fraction = Config{}.cross_axis_fraction; }},
      {"band compensation",
       [](const Config& f, Config& t) {
         t.band_compensation_fraction = f.band_compensation_fraction;
         t.band_compensation_min_px = f.band_compensation_min_px;
       },
       [](const Config& c) { return c.band_compensation_fraction > 0.f; },
       [](Config& c) {
         c.band_compensation_fraction = Config::kBandCompensationDesignFraction;
         c.band_compensation_min_px = Config{}.band_compensation_min_px;
       }},
      {"strip compensation",
       [](const Config& f, Config& t) {
         t.cross_compensation_px = f.cross_compensation_px;
         t.cross_compensation_min_px = f.cross_compensation_min_px;
       },
       [](const Config& c) { return c.cross_compensation_px > 0; },
       [](Config& c) {
         const Config d;
         c.cross_compensation_px = d.cross_compensation_px;
         c.cross_compensation_min_px = d.cross_compensation_min_px;
       }},
      {"trimmed fit", [](const Config& f, Config& t) { t.fit = f.fit; },
       [](const Config& c) { return c.fit == edgeflow::LineFitKind::kTrimmed; },
       [](Config& c) { c.fit = edgeflow::LineFitKind::kTrimmed; }},
      {"Gauss-Newton refinement", [](const Config& f, Config& t) { t.refine_iterations = f.refine_iterations; },
       [](const Config& c) { return c.refine_iterations > 0; }, [](Config& c) { c.refine_iterations = Config{}.refine_iterations; }},
      {"height filter", [](const Config& f, Config& t) { t.height_filter = f.height_filter; },
       [](const Config& c) { return c.height_filter.enabled; },
       [](Config& c) {
         c.height_filter = Config{}.height_filter;
         c.height_filter.enabled = true;
       }},
      {"sub-pixel SAD minimum",
       [](const Config& f, Config& t) {
         t.subpixel = f.subpixel;
         t.subpixel_method = f.subpixel_method;
       },
       [](const Config& c) { return c.subpixel; },
       [](Config& c) {
         c.subpixel = true;
         c.subpixel_method = Config{}.subpixel_method;
       }},
      {"central-difference gradient", [](const Config& f, Config& t) { t.gradient = f.gradient; },
       [](const Config& c) { return c.gradient == edgeflow::GradientKind::kCentralDifference; },
       [](Config& c) { c.gradient = edgeflow::GradientKind::kCentralDifference; }},
  };
  return list;
}

edgeflow::Config every_addition_on(const edgeflow::Config& full) {
  edgeflow::Config c = full;
  for (const Addition& a : additions()) {
    if (!a.on(c)) a.enable(c);
  }
  return c;
}

std::vector<AblationVariant> ablation_variants(const edgeflow::Config& full) {
  const edgeflow::Config paper = paper_method_config(full);
  const edgeflow::Config all_on = every_addition_on(full);
  std::vector<AblationVariant> out;
  out.push_back({"paper", paper});
  for (const Addition& a : additions()) {
    AblationVariant v{std::string("paper + ") + a.name, paper};
    a.copy(all_on, v.config);
    out.push_back(v);
  }
  out.push_back({"full", full});
  for (const Addition& a : additions()) {
    const bool on = a.on(full);
    AblationVariant v{std::string(on ? "full - " : "full + ") + a.name, full};
    a.copy(on ? paper : all_on, v.config);
    out.push_back(v);
  }
  return out;
}

namespace {

struct Scored {
  std::vector<TakeResult> takes;
  AxisMetrics pooled;
  int pooled_frames = 0;
};

Scored score(const std::vector<std::string>& dirs, const EvalOptions& options, CalibrationProtocol protocol,
             const Sessions& sessions, double window_s) {
  ProtocolEvaluator evaluator(options, protocol, sessions, dirs, window_s);
  Scored s;
  for (const std::string& d : dirs) {
    s.takes.push_back(evaluator.evaluate(d));
    s.pooled_frames += s.takes.back().common_frames;
  }
  s.pooled = pooled_metrics(s.takes, false);
  return s;
}

std::string row(const std::string& variant, const std::string& take, int frames, const AxisMetrics& m) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "| %s | %s | %d | %.4f | %.4f | %.3f | %.3f |\n", variant.c_str(), take.c_str(), frames,
                m.mse_x, m.mse_y, m.nmxm_x, m.nmxm_y);
  return buf;
}

// The addition's effect, with - without: pooled changes and on how many (take, axis) MSEs it is lower.
std::string effect(const Scored& with, const Scored& without) {
  int lower = 0, total = 0;
  for (std::size_t k = 0; k < with.takes.size() && k < without.takes.size(); ++k) {
    const AxisMetrics& a = with.takes[k].edgeflow.metrics;
    const AxisMetrics& b = without.takes[k].edgeflow.metrics;
    lower += (a.mse_x < b.mse_x) + (a.mse_y < b.mse_y);
    total += 2;
  }
  char buf[256];
  std::snprintf(buf, sizeof(buf), " %+.4f | %+.4f | %+.3f | %+.3f | %d/%d |", with.pooled.mse_x - without.pooled.mse_x,
                with.pooled.mse_y - without.pooled.mse_y, with.pooled.nmxm_x - without.pooled.nmxm_x,
                with.pooled.nmxm_y - without.pooled.nmxm_y, lower, total);
  return buf;
}

}  // namespace

std::string ablation_table(const std::vector<std::string>& dirs, const EvalOptions& options, CalibrationProtocol protocol,
                           const Sessions& sessions, double window_s) {
  EvalOptions o = options;
  o.paper_config.reset();
  std::vector<AblationVariant> variants = ablation_variants(options.config);
  std::vector<Scored> scored;
  std::ostringstream os;
  os << "| variant | take | frames | MSE x | MSE y | NMXM x | NMXM y |\n|---|---|---|---|---|---|---|\n";
  for (const AblationVariant& v : variants) {
    o.config = v.config;
    scored.push_back(score(dirs, o, protocol, sessions, window_s));
    for (const TakeResult& t : scored.back().takes) os << row(v.name, t.name, t.common_frames, t.edgeflow.metrics);
    os << row(v.name, "**pooled**", scored.back().pooled_frames, scored.back().pooled);
  }
  // variants: paper, paper + a_1..a_n, full, full - a_1..a_n.
  const std::size_t n = additions().size();
  os << "\nEffect of each addition (with it minus without it; pooled; MSE lower on k of the take-axis pairs):\n\n"
     << "| addition | over paper: ΔMSE x | ΔMSE y | ΔNMXM x | ΔNMXM y | lower MSE | in full: ΔMSE x | ΔMSE y | ΔNMXM x | "
        "ΔNMXM y | lower MSE |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < n; ++i) {
    // In full: full minus full - X, or full + X minus full where the core has X off.
    const bool on = additions()[i].on(options.config);
    os << "| " << additions()[i].name << (on ? "" : " (off in full)") << " |" << effect(scored[1 + i], scored[0])
       << (on ? effect(scored[n + 1], scored[n + 2 + i]) : effect(scored[n + 2 + i], scored[n + 1])) << "\n";
  }
  return os.str();
}

}  // namespace edgeflight::offline
