// recording_fuzz: damages recordings and dataset folders in every way a disk, a crash or a bad copy
// does, and checks every reader of them.
//
// Recordings: real EdgeFlight samples (generated types, CDR as on the wire) written by ef_mcap's
// Writer with the recorder's schemas and channel metadata (zstd, lz4, uncompressed), plus any
// --recording FILE given. Mutations: truncation, bit flips (anywhere, inside a chunk, inside the
// summary), chunk length fields set to huge / too small / off-by-one values, two top-level records
// swapped, a chunk group deleted. For each case:
//   - in process (this binary is built with ASan + UBSan): Reader::read with and without the
//     index, info, recover: no crash, messages read <= written, and read + lost == written
//     whenever the read says its loss count is exact (nothing uncounted, file complete);
//   - every --efctl-every'th case, the efctl commands as separate processes (info, export,
//     recover, and play --dry-run on a subset), each under a time limit: no signal, no hang,
//     exit 0 exactly when everything was read, 3 (data lost) or 1 (nothing readable) otherwise,
//     and the counts it prints add up the same way.
// Dataset folders: a copy of a small generated stereo-board take with its stamp file cut short,
// reversed, deleted, garbled, and image files truncated or removed; `efctl flow` must end with
// exit 0 and frames processed, or a non-zero exit and a one-line error - never a crash or a hang.
//
// Bounded by --cases and --seconds; prints one line per failure and a summary
//   recording_fuzz: N cases (M with efctl runs), F failed
// and exits non-zero when anything failed.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "EdgeFlowResultPubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "StereoFramePubSubTypes.h"
#include "edgeflight/introspection/type_model.hpp"
#include "edgeflight/mcap/mcap.hpp"

namespace fs = std::filesystem;
namespace mc = edgeflight::mcap;
namespace msg = edgeflight::msg;

namespace {

struct Options {
  std::string efctl;
  std::string work = "/tmp/ef_recording_fuzz";
  std::vector<std::string> recordings;
  unsigned seed = 1;
  int cases = 3000;
  double seconds = 300.0;
  int efctl_every = 10;
  double command_timeout_s = 60.0;
  bool keep = false;  // keep the work folder (base files, failed cases) for a look afterwards
};

using Bytes = std::vector<std::uint8_t>;

Bytes read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& p, const Bytes& b) {
  std::error_code ec;
  fs::remove(p, ec);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

template <typename Support, typename T>
Bytes cdr_of(T& sample) {
  Support support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(support.getSerializedSizeProvider(&sample)());
  support.serialize(&sample, &payload);
  return Bytes(payload.data, payload.data + payload.length);
}

// A short flight as the recorder writes it: IMU at 500 Hz, frames at 25 Hz, flow results.
std::uint64_t make_recording(const fs::path& path, mc::Compression compression, std::uint64_t chunk_bytes) {
  mc::Writer w;
  mc::WriterOptions o;
  o.compression = compression;
  o.chunk_size_bytes = chunk_bytes;
  o.chunk_duration_ns = 200'000'000;
  if (!w.open(path.string(), o)) {
    std::fprintf(stderr, "recording_fuzz: cannot write %s: %s\n", path.c_str(), w.error().c_str());
    std::exit(2);
  }
  const auto& reg = edgeflight::introspection::builtin_registry();
  auto channel = [&](const char* topic, const char* type, const char* reliability) {
    const auto schema = w.add_schema(type, "omgidl", *reg.schema_text(type));
    return w.add_channel(schema, topic, "cdr",
                         {{"reliability", reliability}, {"durability", "volatile"}, {"history_depth", "5"},
                          {"dds_type", type}});
  };
  const auto imu_ch = channel("pocket1/hw/imu", "edgeflight::msg::ImuSample", "best_effort");
  const auto frame_ch = channel("pocket1/hw/stereo_frame", "edgeflight::msg::StereoFrame", "best_effort");
  const auto flow_ch = channel("pocket1/edgeflow/flow", "edgeflight::msg::EdgeFlowResult", "best_effort");
  std::uint64_t n = 0;
  const std::uint64_t t0 = 1'700'000'000'000'000'000ull;
  std::mt19937 rng(7);
  for (std::uint32_t k = 0; k < 1500; ++k) {  // 3 s
    const std::uint64_t t = t0 + k * 2'000'000ull;
    msg::ImuSample imu;
    imu.stamp_ns(t);
    imu.seq(k);
    imu.gyro_rad_s({0.01 * k, -0.02, 0.003});
    auto b = cdr_of<msg::ImuSamplePubSubType>(imu);
    w.write(imu_ch, k, t + 300'000, t, b);
    ++n;
    if (k % 20 == 0) {
      msg::StereoFrame f;
      f.stamp_ns(t);
      f.seq(k / 20);
      f.width_px(32);
      f.height_px(24);
      std::vector<std::uint8_t> px(32 * 24);
      for (auto& p : px) p = static_cast<std::uint8_t>(rng());
      f.left(px);
      f.right(px);
      auto fb = cdr_of<msg::StereoFramePubSubType>(f);
      w.write(frame_ch, k / 20, t + 500'000, t, fb);
      msg::EdgeFlowResult r;
      r.stamp_ns(t + 900'000);
      r.seq(k / 20);
      r.source_stamp_ns(t);
      r.flow_x_px(0.5f);
      r.height_m(1.0f);
      r.height_valid(true);
      auto rb = cdr_of<msg::EdgeFlowResultPubSubType>(r);
      w.write(flow_ch, k / 20, t + 1'000'000, t + 900'000, rb);
      n += 2;
    }
  }
  if (!w.close()) std::exit(2);
  return n;
}

// Top-level records of a file: (offset, total length incl. the 9-byte prefix, opcode).
struct Rec {
  std::size_t at, len;
  std::uint8_t op;
};
std::vector<Rec> records_of(const Bytes& b) {
  std::vector<Rec> out;
  std::size_t at = 8;
  while (at + 9 <= b.size()) {
    std::uint64_t len = 0;
    std::memcpy(&len, b.data() + at + 1, 8);
    if (len > b.size() - at - 9) break;
    out.push_back({at, static_cast<std::size_t>(9 + len), b[at]});
    at += 9 + len;
  }
  return out;
}

struct Mutation {
  std::string what;
  Bytes bytes;
};

Mutation mutate(const Bytes& good, std::mt19937& rng) {
  Mutation m{"", good};
  auto& b = m.bytes;
  const auto recs = records_of(good);
  std::vector<Rec> chunks;
  for (const auto& r : recs)
    if (r.op == 0x06) chunks.push_back(r);
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % std::max<std::size_t>(n, 1)); };
  switch (rng() % 8) {
    case 0: {
      const std::size_t n = pick(good.size());
      b.resize(n);
      m.what = "truncated to " + std::to_string(n);
      break;
    }
    case 1: {
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int k = 0; k < flips; ++k) b[pick(b.size())] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      m.what = std::to_string(flips) + " bit flips anywhere";
      break;
    }
    case 2: {
      if (chunks.empty()) break;
      const Rec c = chunks[pick(chunks.size())];
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) b[c.at + 9 + pick(c.len - 9)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      m.what = std::to_string(flips) + " bit flips in the chunk at " + std::to_string(c.at);
      break;
    }
    case 3: {
      if (chunks.empty()) break;
      const Rec c = chunks[pick(chunks.size())];
      const std::uint64_t choices[] = {0xFFFFFFFFFFFFull, 0, 40, c.len - 9 - 1, c.len - 9 + 1, static_cast<std::uint64_t>(rng())};
      const std::uint64_t v = choices[pick(6)];
      std::memcpy(b.data() + c.at + 1, &v, 8);
      m.what = "length field of the chunk at " + std::to_string(c.at) + " set to " + std::to_string(v);
      break;
    }
    case 4: {
      if (recs.size() < 2) break;
      const Rec r = recs[pick(recs.size())];
      const std::uint64_t v = static_cast<std::uint64_t>(rng()) << (rng() % 32);
      std::memcpy(b.data() + r.at + 1, &v, 8);
      m.what = "length field of the record (op " + std::to_string(r.op) + ") at " + std::to_string(r.at) + " set to " + std::to_string(v);
      break;
    }
    case 5: {
      // Two chunk groups (chunk + its MessageIndex records) swapped.
      if (chunks.size() < 2) break;
      std::size_t i = pick(chunks.size()), j = pick(chunks.size());
      if (i == j) j = (i + 1) % chunks.size();
      if (i > j) std::swap(i, j);
      auto group_end = [&](const Rec& c) {
        std::size_t e = c.at + c.len;
        for (const auto& r : recs)
          if (r.at == e && r.op == 0x07) e += r.len;
        return e;
      };
      const std::size_t a0 = chunks[i].at, a1 = group_end(chunks[i]), b0 = chunks[j].at, b1 = group_end(chunks[j]);
      Bytes out(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(a0));
      out.insert(out.end(), good.begin() + static_cast<std::ptrdiff_t>(b0), good.begin() + static_cast<std::ptrdiff_t>(b1));
      out.insert(out.end(), good.begin() + static_cast<std::ptrdiff_t>(a1), good.begin() + static_cast<std::ptrdiff_t>(b0));
      out.insert(out.end(), good.begin() + static_cast<std::ptrdiff_t>(a0), good.begin() + static_cast<std::ptrdiff_t>(a1));
      out.insert(out.end(), good.begin() + static_cast<std::ptrdiff_t>(b1), good.end());
      b.swap(out);
      m.what = "chunk groups at " + std::to_string(a0) + " and " + std::to_string(b0) + " swapped";
      break;
    }
    case 6: {
      // Bit flips in the summary section (after DataEnd).
      std::size_t data_end = 0;
      for (const auto& r : recs)
        if (r.op == 0x0F) data_end = r.at;
      if (data_end == 0) break;
      const int flips = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < flips; ++k) b[data_end + pick(b.size() - data_end)] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      m.what = std::to_string(flips) + " bit flips in the summary";
      break;
    }
    case 7: {
      // A chunk group cut out (as a bad copy that skipped a block would).
      if (chunks.empty()) break;
      const Rec c = chunks[pick(chunks.size())];
      std::size_t e = c.at + c.len;
      for (const auto& r : recs)
        if (r.at == e && r.op == 0x07) e += r.len;
      b.erase(b.begin() + static_cast<std::ptrdiff_t>(c.at), b.begin() + static_cast<std::ptrdiff_t>(e));
      m.what = "chunk group at " + std::to_string(c.at) + " removed";
      break;
    }
  }
  if (m.what.empty()) {
    b.resize(pick(good.size()));
    m.what = "truncated to " + std::to_string(b.size());
  }
  return m;
}

struct Run {
  int status = -1;       // exit status, or -1
  int signal = 0;        // terminating signal, or 0
  bool timed_out = false;
  std::string err;       // stderr
};

Run run(const std::vector<std::string>& argv, double timeout_s, const fs::path& err_file) {
  Run r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_RDWR);
    const int ef = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(devnull, 0);
    ::dup2(devnull, 1);
    ::dup2(ef, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int st = 0;
  while (true) {
    const pid_t w = ::waitpid(pid, &st, WNOHANG);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      r.timed_out = true;
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
      break;
    }
    ::usleep(2000);
  }
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
  std::ifstream in(err_file);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

struct Checker {
  int failed = 0;
  void fail(const std::string& where, const std::string& what) {
    ++failed;
    if (failed <= 50) std::printf("FAIL %s: %s\n", where.c_str(), what.c_str());
  }
};

// The in-process readers on one damaged file written with `written` messages.
void check_library(const fs::path& file, std::uint64_t written, const std::string& where, Checker& c) {
  mc::Reader r;
  std::string error;
  if (!r.open(file.string(), error)) return;  // shorter than the magic, or not MCAP: refused, fine
  for (const bool index : {true, false}) {
    mc::ReadOptions o;
    o.use_index = index;
    const auto rep = r.read([](const mc::MessageView&) { return true; }, o);
    const std::string w = where + (index ? " [read]" : " [read, scan]");
    if (rep.messages > written) c.fail(w, "read " + std::to_string(rep.messages) + " of " + std::to_string(written));
    if (rep.messages + rep.lost_messages > written && !rep.lost_uncounted)
      c.fail(w, "read " + std::to_string(rep.messages) + " + lost " + std::to_string(rep.lost_messages) + " > written " +
                    std::to_string(written));
    if (rep.complete && !rep.lost_uncounted && rep.messages + rep.lost_messages != written)
      c.fail(w, "exact accounting does not add up: read " + std::to_string(rep.messages) + " + lost " +
                    std::to_string(rep.lost_messages) + " != written " + std::to_string(written));
    if (rep.messages < written && !rep.data_lost() && rep.complete)
      c.fail(w, "read " + std::to_string(rep.messages) + " of " + std::to_string(written) + " but reports no loss");
  }
  const auto info = r.info();
  if (info.message_count > written) c.fail(where + " [info]", "counts " + std::to_string(info.message_count));
  const fs::path out = file.string() + ".recovered";
  const auto rr = mc::recover(file.string(), out.string());
  if (rr.ok) {
    mc::Reader back;
    if (!back.open(out.string(), error)) c.fail(where + " [recover]", "output unreadable: " + error);
    else {
      const auto b = back.read({});
      if (b.messages != rr.input.messages || b.data_lost() || !b.complete)
        c.fail(where + " [recover]", "copy holds " + std::to_string(b.messages) + ", recover said " +
                                         std::to_string(rr.input.messages));
    }
  }
  std::error_code ec;
  fs::remove(out, ec);
}

// "messages: read R, lost L (+ an unknown number)" from a command's stderr.
bool parse_counts(const std::string& err, std::uint64_t& read, std::uint64_t& lost, bool& unknown) {
  static const std::regex re(R"(messages: read (\d+), lost (\d+)( \(\+ an unknown number\))?)");
  std::smatch m;
  if (!std::regex_search(err, m, re)) return false;
  read = std::stoull(m[1]);
  lost = std::stoull(m[2]);
  unknown = m[3].matched;
  return true;
}

void check_efctl(const Options& opt, const fs::path& file, std::uint64_t written, bool with_play, const std::string& where,
                 Checker& c) {
  const fs::path err = opt.work + "/efctl.err";
  const fs::path out = file.string() + ".efctl-recovered";
  std::vector<std::vector<std::string>> cmds = {
      {opt.efctl, "info", file.string()},
      {opt.efctl, "export", file.string(), "--topic", "hw/imu", "--csv", "/dev/null"},
      {opt.efctl, "recover", file.string(), "-o", out.string()},
  };
  if (with_play)
    cmds.push_back({opt.efctl, "play", file.string(), "--dry-run", "--rate", "1000", "--wait-subscribers", "0",
                    "--settle", "0", "--domain", "231"});
  for (const auto& cmd : cmds) {
    const Run r = run(cmd, opt.command_timeout_s, err);
    const std::string w = where + " [efctl " + cmd[1] + "]";
    if (r.timed_out) {
      c.fail(w, "hung (killed after " + std::to_string(opt.command_timeout_s) + " s)");
      continue;
    }
    if (r.signal != 0) {
      c.fail(w, "killed by signal " + std::to_string(r.signal) + "\n" + r.err.substr(0, 2000));
      continue;
    }
    if (r.err.find("runtime error:") != std::string::npos || r.err.find("ERROR: AddressSanitizer") != std::string::npos) {
      c.fail(w, "sanitizer report\n" + r.err.substr(0, 2000));
      continue;
    }
    if (r.status != 0 && r.status != 1 && r.status != 3) c.fail(w, "exit status " + std::to_string(r.status));
    std::uint64_t read = 0, lost = 0;
    bool unknown = false;
    const bool counted = parse_counts(r.err, read, lost, unknown);
    if (r.status == 0 && counted && read != written && cmd[1] != "export" && cmd[1] != "recover")
      c.fail(w, "exit 0 but read " + std::to_string(read) + " of " + std::to_string(written));
    if (r.status == 0 && counted && (lost > 0 || unknown) && cmd[1] != "recover")
      c.fail(w, "exit 0 although it reports lost data");
    if (r.status == 3 && !counted) c.fail(w, "exit 3 without the counts line:\n" + r.err.substr(0, 500));
    if (counted && read > written) c.fail(w, "read " + std::to_string(read) + " of " + std::to_string(written));
    if (counted && !unknown && read + lost != written && r.err.find("the file is unfinished") == std::string::npos)
      c.fail(w, "read " + std::to_string(read) + " + lost " + std::to_string(lost) + " != written " + std::to_string(written));
    if (r.status == 1 && r.err.empty()) c.fail(w, "exit 1 without a message");
  }
  std::error_code ec;
  fs::remove(out, ec);
}

// A small stereo-board take: 256x96 side-by-side BMPs (8-bit gray) with %i.bmp.tme stamps.
void write_bmp(const fs::path& p, int w, int h, std::mt19937& rng) {
  const int row = (w + 3) & ~3;
  const std::uint32_t data_off = 14 + 40 + 1024, size = data_off + static_cast<std::uint32_t>(row * h);
  Bytes b(size, 0);
  auto u32 = [&](std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); };
  auto u16 = [&](std::size_t at, std::uint16_t v) { std::memcpy(b.data() + at, &v, 2); };
  b[0] = 'B';
  b[1] = 'M';
  u32(2, size);
  u32(10, data_off);
  u32(14, 40);
  u32(18, static_cast<std::uint32_t>(w));
  u32(22, static_cast<std::uint32_t>(h));
  u16(26, 1);
  u16(28, 8);
  u32(46, 256);
  for (int k = 0; k < 256; ++k) {
    b[54 + 4 * k] = b[55 + 4 * k] = b[56 + 4 * k] = static_cast<std::uint8_t>(k);
  }
  for (std::uint32_t k = data_off; k < size; ++k) b[k] = static_cast<std::uint8_t>(rng());
  write_file(p, b);
}

void check_dataset(const Options& opt, int trial, std::mt19937& rng, Checker& c) {
  const fs::path dir = fs::path(opt.work) / ("take_" + std::to_string(trial % 4));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  const int n = 12;
  std::vector<double> stamps;
  for (int k = 0; k < n; ++k) {
    write_bmp(dir / (std::to_string(k + 1) + ".bmp"), 256, 96, rng);
    stamps.push_back(10.0 + 0.04 * k);
  }
  std::string what;
  auto write_stamps = [&](const std::vector<std::string>& lines) {
    std::ofstream s(dir / "%i.bmp.tme");
    for (const auto& l : lines) s << l << "\n";
  };
  std::vector<std::string> lines;
  for (double t : stamps) lines.push_back(std::to_string(t));
  switch (rng() % 6) {
    case 0:
      lines.resize(rng() % n);
      what = "stamps cut to " + std::to_string(lines.size());
      break;
    case 1:
      std::reverse(lines.begin(), lines.end());
      what = "stamps reversed";
      break;
    case 2:
      lines[rng() % n] = "garbage";
      what = "a stamp garbled";
      break;
    case 3:
      fs::remove(dir / (std::to_string(1 + rng() % n) + ".bmp"));
      what = "an image removed";
      break;
    case 4: {
      const fs::path p = dir / (std::to_string(1 + rng() % n) + ".bmp");
      fs::resize_file(p, rng() % fs::file_size(p));
      what = "an image truncated";
      break;
    }
    default:
      what = "no stamp file";
      lines.clear();
      break;
  }
  if (what != "no stamp file") write_stamps(lines);
  const std::string where = "dataset case " + std::to_string(trial) + " (" + what + ")";
  const Run r = run({opt.efctl, "flow", dir.string(), "--csv", "/dev/null"}, opt.command_timeout_s, fs::path(opt.work) / "flow.err");
  if (r.timed_out) c.fail(where, "efctl flow hung");
  else if (r.signal != 0) c.fail(where, "efctl flow killed by signal " + std::to_string(r.signal) + "\n" + r.err.substr(0, 2000));
  else if (r.err.find("runtime error:") != std::string::npos || r.err.find("AddressSanitizer") != std::string::npos)
    c.fail(where, "sanitizer report\n" + r.err.substr(0, 2000));
  else if (r.status != 0 && r.err.empty()) c.fail(where, "exit " + std::to_string(r.status) + " without a message");
  else if (r.status == 0 && (what == "stamps reversed" || what == "no stamp file" ||
                             (what.rfind("stamps cut", 0) == 0)))
    c.fail(where, "exit 0 on a folder whose stamps do not cover its images");
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "recording_fuzz: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--efctl") opt.efctl = next();
    else if (a == "--work") opt.work = next();
    else if (a == "--recording") opt.recordings.push_back(next());
    else if (a == "--seed") opt.seed = static_cast<unsigned>(std::stoul(next()));
    else if (a == "--cases") opt.cases = std::stoi(next());
    else if (a == "--seconds") opt.seconds = std::stod(next());
    else if (a == "--efctl-every") opt.efctl_every = std::max(1, std::stoi(next()));
    else if (a == "--keep") opt.keep = true;
    else {
      std::fprintf(stderr,
                   "usage: recording_fuzz --efctl PATH [--work DIR] [--recording FILE.mcap]... [--seed N] "
                   "[--cases N] [--seconds S] [--efctl-every K] [--keep]\n");
      return 2;
    }
  }
  if (opt.efctl.empty() || !fs::exists(opt.efctl)) {
    std::fprintf(stderr, "recording_fuzz: --efctl %s: no such executable\n", opt.efctl.c_str());
    return 2;
  }
  std::error_code ec;
  fs::remove_all(opt.work, ec);
  fs::create_directories(opt.work);
  struct Base {
    fs::path path;
    Bytes bytes;
    std::uint64_t written;
  };
  std::vector<Base> bases;
  int k = 0;
  for (const auto comp : {mc::Compression::kZstd, mc::Compression::kLz4, mc::Compression::kNone}) {
    const fs::path p = fs::path(opt.work) / ("base_" + std::to_string(k++) + ".mcap");
    const std::uint64_t n = make_recording(p, comp, comp == mc::Compression::kNone ? 64u << 10 : 16u << 10);
    bases.push_back({p, read_file(p), n});
  }
  for (const auto& r : opt.recordings) {
    mc::Reader rd;
    std::string error;
    if (!rd.open(r, error)) {
      std::fprintf(stderr, "recording_fuzz: %s: %s\n", r.c_str(), error.c_str());
      return 2;
    }
    const auto rep = rd.read({});
    if (rep.data_lost() || !rep.complete) {
      std::fprintf(stderr, "recording_fuzz: %s is damaged already: %s\n", r.c_str(), rep.error.c_str());
      return 2;
    }
    bases.push_back({r, read_file(r), rep.messages});
  }
  std::mt19937 rng(opt.seed);
  Checker c;
  // The undamaged files first: every reader gets everything, and every command exits 0.
  for (const auto& b : bases) {
    check_library(b.path, b.written, "undamaged " + b.path.string(), c);
    check_efctl(opt, b.path, b.written, true, "undamaged " + b.path.string(), c);
  }
  const auto start = std::chrono::steady_clock::now();
  int cases = 0, with_efctl = 0, datasets = 0;
  const fs::path file = fs::path(opt.work) / "case.mcap";
  for (; cases < opt.cases; ++cases) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > opt.seconds) break;
    if (cases % 50 == 49) {
      check_dataset(opt, datasets++, rng, c);
      continue;
    }
    const Base& b = bases[rng() % bases.size()];
    const Mutation m = mutate(b.bytes, rng);
    write_file(file, m.bytes);
    const std::string where = "case " + std::to_string(cases) + " (" + b.path.filename().string() + ": " + m.what + ")";
    const int failed_before = c.failed;
    check_library(file, b.written, where, c);
    if (cases % opt.efctl_every == 0) {
      check_efctl(opt, file, b.written, cases % (opt.efctl_every * 10) == 0, where, c);
      ++with_efctl;
    }
    if (c.failed > failed_before) {
      // The damaged file stays for a look: the line above names the case.
      fs::copy_file(file, fs::path(opt.work) / ("failed_case_" + std::to_string(cases) + ".mcap"),
                    fs::copy_options::overwrite_existing, ec);
    }
  }
  std::printf("recording_fuzz: %d cases (%d with efctl runs, %d dataset folders) in %.0f s, %d failed\n", cases, with_efctl,
              datasets, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), c.failed);
  if (c.failed == 0 && !opt.keep) fs::remove_all(opt.work, ec);
  else std::printf("recording_fuzz: files kept in %s\n", opt.work.c_str());
  return c.failed == 0 ? 0 : 1;
}
