// Writer/reader round trips, truncation at many offsets, CRC checks, IO errors and recover.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "edgeflight/mcap/mcap.hpp"

namespace em = edgeflight::mcap;
namespace fs = std::filesystem;

namespace {

struct Msg {
  std::string topic;
  std::uint32_t sequence = 0;
  std::uint64_t log_ns = 0, publish_ns = 0;
  std::vector<std::uint8_t> data;
  bool operator==(const Msg&) const = default;
};

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("ef_mcap_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::vector<std::uint8_t> read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write_file(const fs::path& p, const std::vector<std::uint8_t>& b, std::size_t n) {
  // A fresh inode each time: truncating a file with dirty pages makes ext4 flush them first.
  std::error_code ec;
  fs::remove(p, ec);
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(n));
}

std::vector<Msg> collect_scan(const em::Reader& r, em::ScanResult* result = nullptr) {
  std::vector<Msg> out;
  const auto res = r.scan([&](const em::MessageView& v) {
    out.push_back({v.channel->topic, v.sequence, v.log_time_ns, v.publish_time_ns,
                   std::vector<std::uint8_t>(v.data.begin(), v.data.end())});
    return true;
  });
  if (result != nullptr) *result = res;
  return out;
}

std::vector<Msg> collect_indexed(const em::Reader& r, std::string& error) {
  std::vector<Msg> out;
  const bool ok = r.read_indexed(
      [&](const em::MessageView& v) {
        out.push_back({v.channel->topic, v.sequence, v.log_time_ns, v.publish_time_ns,
                       std::vector<std::uint8_t>(v.data.begin(), v.data.end())});
        return true;
      },
      error);
  if (!ok) out.clear();
  return out;
}

std::vector<Msg> make_messages(int count) {
  const char* topics[3] = {"pocket1/a", "pocket1/b", "pocket1/c"};
  std::vector<Msg> out;
  for (int k = 0; k < count; ++k) {
    Msg m;
    const int c3 = k % 3;
    m.topic = topics[c3];
    m.sequence = static_cast<std::uint32_t>(k);
    // log times mostly increase, with a little reordering across channels
    m.log_ns = 1'000'000'000ull + static_cast<std::uint64_t>(k) * 1'000'000ull + (c3 == 1 ? 1'500'000ull : 0);
    m.publish_ns = m.log_ns - 12345;
    const std::size_t size = k % 17 == 0 ? 0 : static_cast<std::size_t>((k * 7919) % 3000);
    for (std::size_t b = 0; b < size; ++b) m.data.push_back(static_cast<std::uint8_t>(b * 31 + static_cast<std::size_t>(k)));
    out.push_back(std::move(m));
  }
  return out;
}

// Writes `messages` on three channels. flush_every > 0 closes a chunk after that many messages,
// otherwise chunks close by size. close == false leaves the file as a SIGKILL would.
bool write_recording(const fs::path& path, em::Compression c, const std::vector<Msg>& messages, int flush_every,
                     bool close = true) {
  em::WriterOptions o;
  o.compression = c;
  o.chunk_size_bytes = flush_every > 0 ? (1u << 30) : 20000;
  o.chunk_duration_ns = UINT64_MAX;
  em::Writer w;
  if (!w.open(path.string(), o)) return false;
  const auto s1 = w.add_schema("demo::A", "omgidl", std::string_view("struct A { long x; };"));
  const auto s2 = w.add_schema("demo::B", "omgidl", std::string_view("struct B { octet y; };"));
  if (w.add_schema("demo::A", "omgidl", std::string_view("struct A { long x; };")) != s1) return false;
  const em::Metadata qos = {{"reliability", "best_effort"}, {"durability", "volatile"}, {"history_depth", "5"}};
  std::map<std::string, std::uint16_t> ch = {{"pocket1/a", w.add_channel(s1, "pocket1/a", "cdr", qos)},
                                             {"pocket1/b", w.add_channel(s2, "pocket1/b", "cdr", {})},
                                             {"pocket1/c", w.add_channel(s1, "pocket1/c", "cdr", {{"reliability", "reliable"}})}};
  w.add_channel(s2, "pocket1/silent", "cdr", {});
  int in_chunk = 0;
  for (const auto& m : messages) {
    if (!w.write(ch[m.topic], m.sequence, m.log_ns, m.publish_ns, m.data)) return false;
    if (flush_every > 0 && ++in_chunk == flush_every) {
      if (!w.flush_chunk()) return false;
      in_chunk = 0;
    }
  }
  if (!close) {
    ::raise(SIGKILL);  // only ever called in a forked child
  }
  return w.close();
}

// Runs write_recording in a child that is killed with SIGKILL before it can close the file.
void write_and_kill(const fs::path& path, em::Compression c, const std::vector<Msg>& messages, int flush_every) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    write_recording(path, c, messages, flush_every, false);
    ::_exit(3);  // reached only if writing failed
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child did not die by SIGKILL";
}

// Independent oracle: end offsets of the top-level Chunk records (opcode 0x06), from the
// spec's framing (opcode u8, length u64 LE) alone.
std::vector<std::uint64_t> chunk_ends(const std::vector<std::uint8_t>& b) {
  std::vector<std::uint64_t> ends;
  std::size_t pos = 8;
  while (pos + 9 <= b.size()) {
    std::uint64_t len = 0;
    for (int k = 0; k < 8; ++k) len |= static_cast<std::uint64_t>(b[pos + 1 + static_cast<std::size_t>(k)]) << (8 * k);
    if (len > b.size() - pos - 9) break;
    if (b[pos] == 0x06) ends.push_back(pos + 9 + len);
    if (b[pos] == 0x02) break;
    pos += 9 + static_cast<std::size_t>(len);
  }
  return ends;
}

std::vector<Msg> sorted_by_log_time(std::vector<Msg> m) {
  std::stable_sort(m.begin(), m.end(), [](const Msg& a, const Msg& b) { return a.log_ns < b.log_ns; });
  return m;
}

class McapCompression : public ::testing::TestWithParam<em::Compression> {};

}  // namespace

TEST_P(McapCompression, RoundTripIndexedAndStreaming) {
  const fs::path path = temp_dir() / "round_trip.mcap";
  const auto messages = make_messages(600);
  ASSERT_TRUE(write_recording(path, GetParam(), messages, 0));
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error)) << error;
  ASSERT_TRUE(r.has_index());
  em::ScanResult scan;
  EXPECT_EQ(collect_scan(r, &scan), messages);  // file order = write order
  EXPECT_TRUE(scan.complete);
  EXPECT_EQ(scan.bad_chunks, 0u);
  EXPECT_GT(scan.chunks, 3u);
  EXPECT_EQ(collect_indexed(r, error), sorted_by_log_time(messages)) << error;

  const em::Info info = r.info();
  EXPECT_TRUE(info.complete);
  EXPECT_TRUE(info.indexed);
  EXPECT_EQ(info.status, "complete");
  EXPECT_EQ(info.message_count, 600u);
  EXPECT_EQ(info.chunk_count, scan.chunks);
  const std::string cname = GetParam() == em::Compression::kNone ? "none" : std::string(em::compression_name(GetParam()));
  EXPECT_EQ(info.compression.at(cname), scan.chunks);
  ASSERT_EQ(info.topics.size(), 4u);
  EXPECT_EQ(info.topics[0].topic, "pocket1/a");
  EXPECT_EQ(info.topics[0].schema_name, "demo::A");
  EXPECT_EQ(info.topics[0].count, 200u);
  EXPECT_EQ(info.topics[0].metadata.at("history_depth"), "5");
  EXPECT_EQ(info.topics[0].first_log_time_ns, 1'000'000'000ull);
  EXPECT_EQ(info.topics[0].last_log_time_ns, 1'000'000'000ull + 597'000'000ull);
  EXPECT_NEAR(info.topics[0].rate_hz, 199.0 / 0.597, 1e-6);
  EXPECT_EQ(info.topics[3].topic, "pocket1/silent");
  EXPECT_EQ(info.topics[3].count, 0u);
  EXPECT_EQ(info.start_time_ns, 1'000'000'000ull);
  EXPECT_NE(em::format_info(info).find("pocket1/b"), std::string::npos);

  // A time window returns exactly the messages inside it.
  std::string ranged_error;
  std::vector<Msg> ranged;
  ASSERT_TRUE(r.read_indexed(
      [&](const em::MessageView& v) {
        ranged.push_back({v.channel->topic, v.sequence, v.log_time_ns, v.publish_time_ns, {}});
        return true;
      },
      ranged_error, 1'100'000'000ull, 1'200'000'000ull));
  ASSERT_FALSE(ranged.empty());
  for (const auto& m : ranged) {
    EXPECT_GE(m.log_ns, 1'100'000'000ull);
    EXPECT_LT(m.log_ns, 1'200'000'000ull);
  }
  const auto in_range = std::count_if(messages.begin(), messages.end(), [](const Msg& m) {
    return m.log_ns >= 1'100'000'000ull && m.log_ns < 1'200'000'000ull;
  });
  EXPECT_EQ(ranged.size(), static_cast<std::size_t>(in_range));
}

TEST_P(McapCompression, SigkillLeavesEveryFinishedChunkReadable) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "killed.mcap";
  const auto messages = make_messages(95);
  write_and_kill(path, GetParam(), messages, 10);  // 9 finished chunks, 5 messages lost with the open one
  const auto bytes = read_file(path);
  const auto ends = chunk_ends(bytes);
  ASSERT_EQ(ends.size(), 9u);

  const em::Info info = em::info(path.string());
  EXPECT_TRUE(info.ok);
  EXPECT_FALSE(info.complete);
  EXPECT_EQ(info.status.rfind("unfinished: no footer/summary", 0), 0u) << info.status;
  EXPECT_EQ(info.message_count, 90u);

  const fs::path fixed = dir / "recovered.mcap";
  const auto rr = em::recover(path.string(), fixed.string());
  ASSERT_TRUE(rr.ok) << rr.error;
  EXPECT_FALSE(rr.input_complete);
  EXPECT_EQ(rr.messages, 90u);
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(fixed.string(), error)) << error;
  ASSERT_TRUE(r.has_index());
  const std::vector<Msg> want(messages.begin(), messages.begin() + 90);
  EXPECT_EQ(collect_indexed(r, error), sorted_by_log_time(want)) << error;
  EXPECT_EQ(r.info().topics.size(), 4u) << "channels without messages are kept";
}

TEST_P(McapCompression, TruncationAtManyOffsetsNeverCrashesAndRecoverKeepsCompleteChunks) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "full.mcap";
  const auto messages = make_messages(120);
  ASSERT_TRUE(write_recording(path, GetParam(), messages, 12));
  const auto bytes = read_file(path);
  const auto ends = chunk_ends(bytes);
  ASSERT_EQ(ends.size(), 10u);
  const fs::path cut_path = dir / "cut.mcap";
  const fs::path out_path = dir / "cut_recovered.mcap";
  std::vector<std::size_t> cuts;
  // ~400 evenly spread cuts (a prime-ish stride hits every record kind) plus every chunk boundary.
  const std::size_t stride = std::max<std::size_t>(1, bytes.size() / 400) | 1;
  for (std::size_t n = 0; n < bytes.size(); n += stride) cuts.push_back(n);
  for (auto e : ends)
    for (std::size_t d : {0, 1, 9, 10})
      if (e + d <= bytes.size() && e + d >= 1) cuts.push_back(e + d - 1);
  for (std::size_t n = bytes.size() - 40; n <= bytes.size(); ++n) cuts.push_back(n);
  for (const std::size_t n : cuts) {
    write_file(cut_path, bytes, n);
    std::size_t complete_chunks = 0;
    for (auto e : ends) complete_chunks += e <= n ? 1 : 0;
    const std::vector<Msg> want(messages.begin(), messages.begin() + static_cast<std::ptrdiff_t>(12 * complete_chunks));
    em::Reader r;
    std::string error;
    if (!r.open(cut_path.string(), error)) {
      EXPECT_LT(n, 8u) << "only files shorter than the magic may be refused: " << error;
      continue;
    }
    em::ScanResult scan;
    EXPECT_EQ(collect_scan(r, &scan), want) << "cut at " << n;
    EXPECT_EQ(scan.complete, n == bytes.size()) << n;
    std::error_code ec;
    fs::remove(out_path, ec);
    const auto rr = em::recover(cut_path.string(), out_path.string());
    ASSERT_TRUE(rr.ok) << rr.error;
    em::Reader back;
    ASSERT_TRUE(back.open(out_path.string(), error)) << error;
    ASSERT_TRUE(back.has_index());
    EXPECT_EQ(collect_indexed(back, error), sorted_by_log_time(want)) << "cut at " << n << " " << error;
  }
}

INSTANTIATE_TEST_SUITE_P(All, McapCompression,
                         ::testing::Values(em::Compression::kNone, em::Compression::kZstd, em::Compression::kLz4),
                         [](const auto& p) {
                           return p.param == em::Compression::kNone ? std::string("none")
                                                                    : std::string(em::compression_name(p.param));
                         });

TEST(Mcap, ChunkCrcIsChecked) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "crc.mcap";
  const auto messages = make_messages(30);
  ASSERT_TRUE(write_recording(path, em::Compression::kNone, messages, 10));
  auto bytes = read_file(path);
  const auto ends = chunk_ends(bytes);
  ASSERT_EQ(ends.size(), 3u);
  bytes[ends[1] - 5] ^= 0x40;  // inside the last message of the second chunk
  write_file(path, bytes, bytes.size());
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error));
  em::ScanResult scan;
  auto got = collect_scan(r, &scan);
  EXPECT_EQ(scan.bad_chunks, 1u);
  EXPECT_NE(scan.error.find("CRC"), std::string::npos) << scan.error;
  std::vector<Msg> want(messages.begin(), messages.begin() + 10);
  want.insert(want.end(), messages.begin() + 20, messages.end());
  EXPECT_EQ(got, want);
  EXPECT_FALSE(collect_indexed(r, error).size() == 30);
  EXPECT_NE(error.find("CRC"), std::string::npos) << error;
}

TEST(Mcap, SummaryCrcIsChecked) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "summary_crc.mcap";
  ASSERT_TRUE(write_recording(path, em::Compression::kZstd, make_messages(30), 10));
  auto bytes = read_file(path);
  bytes[bytes.size() - 8 - 29 - 30] ^= 0x01;  // inside the summary offsets
  write_file(path, bytes, bytes.size());
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error));
  EXPECT_FALSE(r.has_index());
  EXPECT_FALSE(r.read_indexed({}, error));
  EXPECT_NE(error.find("summary CRC"), std::string::npos) << error;
  EXPECT_EQ(collect_scan(r).size(), 30u) << "the data section is still readable";
}

TEST(Mcap, UnwritablePathGivesAClearError) {
  em::Writer w;
  EXPECT_FALSE(w.open("/nonexistent-dir/x.mcap", {}));
  EXPECT_NE(w.error().find("/nonexistent-dir/x.mcap"), std::string::npos) << w.error();
  EXPECT_FALSE(w.write(1, 0, 0, 0, {}));
  EXPECT_FALSE(w.close());
}

TEST(Mcap, DiskFullKeepsWhatWasWritten) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "full_disk.mcap";
  // A file-size limit stands in for a full disk: write() fails with EFBIG at the limit.
  struct rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* previous = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit lim = old;
  lim.rlim_cur = 60000;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  em::WriterOptions o;
  o.compression = em::Compression::kNone;
  o.chunk_size_bytes = 4096;
  em::Writer w;
  ASSERT_TRUE(w.open(path.string(), o)) << w.error();
  const auto s = w.add_schema("demo::B", "omgidl", std::string_view("struct B { octet y; };"));
  const auto ch = w.add_channel(s, "pocket1/b", "cdr", {});
  const std::vector<std::uint8_t> payload(1000, 0x5a);
  bool failed = false;
  std::uint64_t accepted = 0;
  for (int k = 0; k < 200 && !failed; ++k) {
    failed = !w.write(ch, static_cast<std::uint32_t>(k), 1000u + static_cast<std::uint64_t>(k), 0, payload);
    if (!failed) ++accepted;
  }
  const bool closed = w.close();
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  ASSERT_TRUE(failed) << "the size limit was never hit";
  EXPECT_FALSE(closed);
  EXPECT_NE(w.error().find("File too large"), std::string::npos) << w.error();
  // Everything up to the last chunk that fitted is there.
  const auto info = em::info(path.string());
  EXPECT_FALSE(info.complete);
  EXPECT_GT(info.message_count, 40u);
  EXPECT_LE(info.message_count, accepted);
  const auto rr = em::recover(path.string(), (dir / "full_disk_recovered.mcap").string());
  ASSERT_TRUE(rr.ok) << rr.error;
  EXPECT_EQ(rr.messages, info.message_count);
}

TEST(Mcap, UnchunkedMessagesAndGarbageAreHandled) {
  // Hand-made file: magic, Header, Schema, Channel, two top-level Messages, then garbage.
  std::vector<std::uint8_t> b = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
  auto u16 = [&](std::uint16_t v) { b.push_back(static_cast<std::uint8_t>(v)); b.push_back(static_cast<std::uint8_t>(v >> 8)); };
  auto u32 = [&](std::uint32_t v) { for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(v >> (8 * k))); };
  auto u64 = [&](std::uint64_t v) { for (int k = 0; k < 8; ++k) b.push_back(static_cast<std::uint8_t>(v >> (8 * k))); };
  auto str = [&](const std::string& s) { u32(static_cast<std::uint32_t>(s.size())); b.insert(b.end(), s.begin(), s.end()); };
  b.push_back(0x01); u64(8); str(""); str("");
  b.push_back(0x03); u64(2 + 4 + 1 + 4 + 6 + 4 + 0); u16(1); str("T"); str("omgidl"); u32(0);
  b.push_back(0x04); u64(2 + 2 + 4 + 1 + 4 + 3 + 4); u16(7); u16(1); str("t"); str("cdr"); u32(0);
  for (std::uint32_t k = 0; k < 2; ++k) {
    b.push_back(0x05); u64(2 + 4 + 8 + 8 + 3); u16(7); u32(k); u64(100 + k); u64(50 + k);
    b.push_back(1); b.push_back(2); b.push_back(static_cast<std::uint8_t>(k));
  }
  b.push_back(0x06); u64(0xFFFFFFFFFFull);  // a chunk claiming far more bytes than exist
  const fs::path path = temp_dir() / "handmade.mcap";
  write_file(path, b, b.size());
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error)) << error;
  em::ScanResult scan;
  const auto got = collect_scan(r, &scan);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].data, (std::vector<std::uint8_t>{1, 2, 1}));
  EXPECT_FALSE(scan.complete);
  EXPECT_NE(scan.error.find("cut off"), std::string::npos) << scan.error;
  const auto rr = em::recover(path.string(), (temp_dir() / "handmade_recovered.mcap").string());
  EXPECT_TRUE(rr.ok) << rr.error;
  EXPECT_EQ(rr.messages, 2u);
  EXPECT_FALSE(em::recover(path.string(), path.string()).ok) << "recover must never overwrite its input";
}

TEST(Mcap, OptionsAreValidated) {
  em::WriterOptions o;
  o.zstd_level = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.chunk_size_bytes = 10;
  try {
    o.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("chunk_size_bytes"), std::string::npos);
  }
  EXPECT_THROW(em::parse_compression("gzip"), std::invalid_argument);
  EXPECT_EQ(em::parse_compression("lz4"), em::Compression::kLz4);
}

namespace {
// Removes this process's scratch files after all tests.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("ef_mcap_test_" + std::to_string(::getpid())), ec);
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);
}  // namespace

TEST(Mcap, CorruptedBytesNeverCrashTheReader) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "fuzz_src.mcap";
  const auto messages = make_messages(60);
  ASSERT_TRUE(write_recording(path, em::Compression::kZstd, messages, 10));
  const auto good = read_file(path);
  std::mt19937 rng(11);
  const fs::path bad = dir / "fuzz.mcap";
  const fs::path out = dir / "fuzz_out.mcap";
  // Every message that comes out of a corrupted file is one that was written, unchanged (chunks
  // carry a CRC), and at most once. The topic is not compared: a flip in a channel record renames
  // a channel, which no checksum covers.
  auto expect_original = [&](const Msg& m, std::vector<bool>& seen, const char* what, int trial) {
    ASSERT_LT(m.sequence, messages.size()) << what << " trial " << trial;
    const Msg& want = messages[m.sequence];
    EXPECT_EQ(m.log_ns, want.log_ns) << what << " trial " << trial;
    EXPECT_EQ(m.publish_ns, want.publish_ns) << what << " trial " << trial;
    EXPECT_EQ(m.data, want.data) << what << " trial " << trial << " seq " << m.sequence;
    EXPECT_FALSE(seen[m.sequence]) << what << " trial " << trial << ": seq " << m.sequence << " twice";
    seen[m.sequence] = true;
  };
  int opened = 0, lost_some = 0, recovered = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto bytes = good;
    const int flips = 1 + static_cast<int>(rng() % 6);
    for (int k = 0; k < flips; ++k) bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    write_file(bad, bytes, bytes.size());
    em::Reader r;
    std::string error;
    if (!r.open(bad.string(), error)) {
      EXPECT_FALSE(error.empty()) << "trial " << trial << ": a refusal must say why";
      continue;
    }
    ++opened;
    em::ScanResult scan;
    const auto scanned = collect_scan(r, &scan);
    std::vector<bool> seen(messages.size(), false);
    for (const auto& m : scanned) expect_original(m, seen, "scan", trial);
    EXPECT_EQ(scan.messages, scanned.size()) << "trial " << trial;
    if (scanned.size() < messages.size()) {
      ++lost_some;
      EXPECT_TRUE(!scan.error.empty() || scan.bad_chunks > 0)
          << "trial " << trial << ": " << messages.size() - scanned.size() << " messages lost without a sign";
    }
    const auto indexed = collect_indexed(r, error);
    std::fill(seen.begin(), seen.end(), false);
    for (const auto& m : indexed) expect_original(m, seen, "indexed", trial);
    std::error_code ec;
    fs::remove(out, ec);
    const auto rr = em::recover(bad.string(), out.string());
    if (!rr.ok) {
      EXPECT_FALSE(rr.error.empty()) << "trial " << trial;
      continue;
    }
    ++recovered;
    em::Reader back;
    ASSERT_TRUE(back.open(out.string(), error)) << error;
    EXPECT_TRUE(back.has_index());
    const auto kept = collect_indexed(back, error);
    EXPECT_EQ(kept.size(), rr.messages) << "trial " << trial << " " << error;
    std::fill(seen.begin(), seen.end(), false);
    for (const auto& m : kept) expect_original(m, seen, "recovered", trial);
  }
  // The flips reach the interesting cases: files that open, lose messages, and recover.
  EXPECT_GT(opened, 0);
  EXPECT_GT(lost_some, 0);
  EXPECT_GT(recovered, 0);
}
