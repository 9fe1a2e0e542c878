// Writer/reader round trips, truncation at many offsets, CRC checks, IO errors and recover.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <set>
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

// Every message in file order, found by scanning the records (the summary is not used).
std::vector<Msg> collect_scan(const em::Reader& r, em::ReadReport* result = nullptr) {
  std::vector<Msg> out;
  em::ReadOptions o;
  o.log_time_order = false;
  o.use_index = false;
  const auto res = r.read([&](const em::MessageView& v) {
    out.push_back({v.channel->topic, v.sequence, v.log_time_ns, v.publish_time_ns,
                   std::vector<std::uint8_t>(v.data.begin(), v.data.end())});
    return true;
  }, o);
  if (result != nullptr) *result = res;
  return out;
}

// Every message in log-time order through the summary's chunk index (empty if the file has none).
std::vector<Msg> collect_indexed(const em::Reader& r, std::string& error, em::ReadReport* result = nullptr) {
  std::vector<Msg> out;
  const auto res = r.read([&](const em::MessageView& v) {
    out.push_back({v.channel->topic, v.sequence, v.log_time_ns, v.publish_time_ns,
                   std::vector<std::uint8_t>(v.data.begin(), v.data.end())});
    return true;
  });
  error = res.error;
  if (result != nullptr) *result = res;
  if (!res.used_index) out.clear();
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

// Offsets of the top-level chunk records.
std::vector<std::uint64_t> chunk_starts(const std::vector<std::uint8_t>& b) {
  std::vector<std::uint64_t> starts;
  std::size_t pos = 8;
  while (pos + 9 <= b.size()) {
    std::uint64_t len = 0;
    for (int k = 0; k < 8; ++k) len |= static_cast<std::uint64_t>(b[pos + 1 + static_cast<std::size_t>(k)]) << (8 * k);
    if (len > b.size() - pos - 9) break;
    if (b[pos] == 0x06) starts.push_back(pos);
    if (b[pos] == 0x02) break;
    pos += 9 + static_cast<std::size_t>(len);
  }
  return starts;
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
  em::ReadReport scan;
  EXPECT_EQ(collect_scan(r, &scan), messages);  // file order = write order
  EXPECT_TRUE(scan.complete);
  EXPECT_EQ(scan.damaged_chunks, 0u);
  EXPECT_FALSE(scan.data_lost());
  EXPECT_TRUE(scan.problems.empty()) << scan.error;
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
  std::vector<Msg> ranged;
  em::ReadOptions window;
  window.start_ns = 1'100'000'000ull;
  window.end_ns = 1'200'000'000ull;
  const auto ranged_report = r.read(
      [&](const em::MessageView& v) {
        ranged.push_back({v.channel->topic, v.sequence, v.log_time_ns, v.publish_time_ns, {}});
        return true;
      },
      window);
  EXPECT_FALSE(ranged_report.data_lost());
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
  EXPECT_FALSE(rr.input.complete);
  EXPECT_EQ(rr.input.messages, 90u);
  EXPECT_FALSE(rr.input.data_lost()) << "a clean cut loses nothing that is in the file: " << rr.input.error;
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
    em::ReadReport scan;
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

TEST(Mcap, ChunkCrcIsCheckedAndTheReadGoesOnPastTheDamagedChunk) {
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
  std::vector<Msg> want(messages.begin(), messages.begin() + 10);
  want.insert(want.end(), messages.begin() + 20, messages.end());
  for (const bool use_index : {false, true}) {
    em::ReadReport rep;
    const auto got = use_index ? collect_indexed(r, error, &rep) : collect_scan(r, &rep);
    EXPECT_EQ(got, use_index ? sorted_by_log_time(want) : want) << use_index;
    EXPECT_EQ(rep.damaged_chunks, 1u);
    EXPECT_EQ(rep.lost_messages, 10u) << "its MessageIndex records say what it held";
    EXPECT_FALSE(rep.lost_uncounted);
    EXPECT_NE(rep.error.find("CRC"), std::string::npos) << rep.error;
  }
  const em::Info info = r.info();
  EXPECT_TRUE(info.verified);
  EXPECT_EQ(info.damaged_chunks, 1u);
  EXPECT_EQ(info.lost_messages, 10u);
  EXPECT_EQ(info.message_count, 20u);
  EXPECT_EQ(info.status.rfind("damaged", 0), 0u) << info.status;
  EXPECT_EQ(r.info(true).message_count, 30u) << "--quick trusts the summary";
}

// The length field of the second chunk record is corrupted (a huge value, and a too-short one).
// With the summary intact the index's length is used and nothing is lost; without it the scan
// finds the next chunk and counts exactly what the broken one held.
TEST(Mcap, CorruptChunkLengthIsSkippedAndCounted) {
  const fs::path dir = temp_dir();
  const auto messages = make_messages(50);
  const fs::path clean = dir / "len_clean.mcap";
  ASSERT_TRUE(write_recording(clean, em::Compression::kZstd, messages, 10));
  const auto original = read_file(clean);
  const auto starts = chunk_starts(original);
  ASSERT_EQ(starts.size(), 5u);
  const std::size_t second = starts[1];
  for (const std::uint64_t bad_len : {0x0000FFFF00000000ull, 40ull}) {
    auto bytes = original;
    for (int k = 0; k < 8; ++k) bytes[second + 1 + k] = static_cast<std::uint8_t>(bad_len >> (8 * k));
    const fs::path path = dir / "len_bad.mcap";
    write_file(path, bytes, bytes.size());
    em::Reader r;
    std::string error;
    ASSERT_TRUE(r.open(path.string(), error));
    em::ReadReport with_index;
    EXPECT_EQ(collect_indexed(r, error, &with_index), sorted_by_log_time(messages)) << bad_len;
    EXPECT_FALSE(with_index.data_lost()) << with_index.error;
    em::ReadReport scan;
    const auto got = collect_scan(r, &scan);
    std::vector<Msg> want(messages.begin(), messages.begin() + 10);
    want.insert(want.end(), messages.begin() + 20, messages.end());
    EXPECT_EQ(got, want) << bad_len;
    EXPECT_EQ(scan.lost_messages, 10u) << bad_len << ": " << scan.error;
    EXPECT_FALSE(scan.lost_uncounted) << bad_len;
    EXPECT_EQ(scan.messages + scan.lost_messages, 50u);
    // recover uses the intact summary: the copy holds everything.
    const fs::path out = dir / "len_recovered.mcap";
    const auto rr = em::recover(path.string(), out.string());
    ASSERT_TRUE(rr.ok) << rr.error;
    EXPECT_EQ(rr.input.messages, 50u);
    EXPECT_TRUE(rr.input.used_index);
  }
}

TEST(Mcap, MagicFollowedByGarbageHasNoReadableMessage) {
  const fs::path dir = temp_dir();
  const fs::path path = dir / "garbage.mcap";
  std::vector<std::uint8_t> bytes = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
  std::uint32_t x = 12345;
  for (int k = 0; k < 200000; ++k) {
    x = x * 1664525u + 1013904223u;
    bytes.push_back(static_cast<std::uint8_t>(x >> 24));
  }
  write_file(path, bytes, bytes.size());
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error)) << error;
  em::ReadReport rep;
  EXPECT_TRUE(collect_scan(r, &rep).empty());
  EXPECT_EQ(rep.messages, 0u);
  EXPECT_FALSE(rep.complete);
  EXPECT_TRUE(rep.lost_uncounted) << "unreadable bytes may have held messages";
  EXPECT_FALSE(rep.problems.empty());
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
  const auto rep = r.read({});
  EXPECT_FALSE(rep.used_index);
  EXPECT_NE(rep.error.find("summary CRC"), std::string::npos) << rep.error;
  EXPECT_EQ(rep.messages, 30u) << "the data section is still readable";
  EXPECT_FALSE(rep.data_lost());
}

// A summary that fails its CRC is not trusted, also not for the schema and channel records the
// scan meets in it: a flipped bit in the summary's copy must not rename the data section's type.
TEST(Mcap, DamagedSummaryCopiesDoNotReplaceTheDataSectionRecords) {
  const fs::path path = temp_dir() / "summary_schema.mcap";
  ASSERT_TRUE(write_recording(path, em::Compression::kZstd, make_messages(30), 10));
  auto bytes = read_file(path);
  const std::string name = "demo::A";
  const auto last = std::search(std::make_reverse_iterator(bytes.end()), std::make_reverse_iterator(bytes.begin()),
                                name.rbegin(), name.rend());
  ASSERT_NE(last, std::make_reverse_iterator(bytes.begin()));
  const auto first = std::search(bytes.begin(), bytes.end(), name.begin(), name.end());
  ASSERT_NE(first, bytes.end() - name.size() - std::distance(std::make_reverse_iterator(bytes.end()), last))
      << "the schema name must appear in the data section and in the summary";
  *(last.base() - 1) ^= 0x04;  // "demo::A" -> "demo::E" in the summary's copy only
  write_file(path, bytes, bytes.size());
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error));
  EXPECT_FALSE(r.has_index());
  std::set<std::string> names;
  const auto rep = r.read([&](const em::MessageView& v) {
    if (v.schema != nullptr) names.insert(v.schema->name);
    return true;
  });
  EXPECT_EQ(rep.messages, 30u);
  EXPECT_EQ(names, (std::set<std::string>{"demo::A", "demo::B"}));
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
  EXPECT_EQ(rr.input.messages, info.message_count);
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
  em::ReadReport scan;
  const auto got = collect_scan(r, &scan);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].data, (std::vector<std::uint8_t>{1, 2, 1}));
  EXPECT_FALSE(scan.complete);
  EXPECT_NE(scan.error.find("cut off"), std::string::npos) << scan.error;
  const auto rr = em::recover(path.string(), (temp_dir() / "handmade_recovered.mcap").string());
  EXPECT_TRUE(rr.ok) << rr.error;
  EXPECT_EQ(rr.input.messages, 2u);
  EXPECT_TRUE(rr.input.lost_uncounted) << "a cut-off chunk may have held messages";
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
  const std::uint64_t good_messages = 60;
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
    em::ReadReport scan;
    const auto scanned = collect_scan(r, &scan);
    std::vector<bool> seen(messages.size(), false);
    for (const auto& m : scanned) expect_original(m, seen, "scan", trial);
    EXPECT_EQ(scan.messages, scanned.size()) << "trial " << trial;
    if (scanned.size() < messages.size()) {
      ++lost_some;
      EXPECT_TRUE(!scan.error.empty() && (scan.data_lost() || !scan.complete))
          << "trial " << trial << ": " << messages.size() - scanned.size() << " messages lost without a sign";
    }
    if (scan.complete && !scan.lost_uncounted) {
      std::string told;
      for (const auto& p : scan.problems) told += "\n  " + p;
      EXPECT_EQ(scan.messages + scan.lost_messages, good_messages) << "trial " << trial << ": exact counts add up" << told;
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
    EXPECT_EQ(kept.size(), rr.input.messages) << "trial " << trial << " " << error;
    std::fill(seen.begin(), seen.end(), false);
    for (const auto& m : kept) expect_original(m, seen, "recovered", trial);
  }
  // The flips reach the interesting cases: files that open, lose messages, and recover.
  EXPECT_GT(opened, 0);
  EXPECT_GT(lost_some, 0);
  EXPECT_GT(recovered, 0);
}

// ---------------------------------------------------------------------------------------------
// Metadata and Attachment records: round trip through the summary and by scanning, CRC checks,
// and reading them past damage elsewhere in the file.

namespace {

std::uint64_t le64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(b[at + static_cast<std::size_t>(k)]) << (8 * k);
  return v;
}

// Offsets of the top-level records with opcode `op`, from the spec's framing alone (up to the footer).
std::vector<std::size_t> records_of(const std::vector<std::uint8_t>& b, std::uint8_t op) {
  std::vector<std::size_t> out;
  std::size_t pos = 8;
  while (pos + 9 <= b.size()) {
    const std::uint64_t len = le64(b, pos + 1);
    if (len > b.size() - pos - 9) break;
    if (b[pos] == op) out.push_back(pos);
    if (b[pos] == 0x02) break;
    pos += 9 + static_cast<std::size_t>(len);
  }
  return out;
}

const std::string kYaml = "controller:\n  rate_hz: 200\n  gains: [1.5, 0.2]\n";
const std::string kScript = "name: hover\nsteps:\n  - hold: 3\n";

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// 30 messages in three chunks; metadata before, between and after them, one attachment between.
void write_file_with_records(const fs::path& path) {
  em::WriterOptions o;
  o.compression = em::Compression::kNone;
  o.chunk_duration_ns = UINT64_MAX;
  o.chunk_size_bytes = 1u << 30;
  em::Writer w;
  ASSERT_TRUE(w.open(path.string(), o)) << w.error();
  const auto s = w.add_schema("demo::A", "omgidl", std::string_view("struct A { long x; };"));
  const auto c = w.add_channel(s, "pocket1/a", "cdr", {});
  ASSERT_TRUE(w.write_metadata("edgeflight", {{"version", "efctl 1.2.3"}, {"command", "efctl record -o x.mcap"}}));
  for (int k = 0; k < 30; ++k) {
    const std::vector<std::uint8_t> data(40, static_cast<std::uint8_t>(k));
    ASSERT_TRUE(w.write(c, static_cast<std::uint32_t>(k), 1000 + static_cast<std::uint64_t>(k), 1000, data));
    if (k % 10 == 9) {
      ASSERT_TRUE(w.flush_chunk());
    }
    if (k == 9) {
      ASSERT_TRUE(w.write_metadata("config/pocket1/controller", {{"yaml", kYaml}, {"pid", "42"}}));
    }
    if (k == 19) {
      ASSERT_TRUE(w.write_attachment("script.yaml", "application/yaml", bytes_of(kScript), 1015, 777));
    }
  }
  ASSERT_TRUE(w.write_metadata("empty", {}));
  ASSERT_TRUE(w.close()) << w.error();
}

void expect_records(const em::FileRecords& r) {
  ASSERT_EQ(r.metadata.size(), 3u);
  EXPECT_EQ(r.metadata[0].name, "edgeflight");
  EXPECT_EQ(r.metadata[0].metadata.at("version"), "efctl 1.2.3");
  EXPECT_EQ(r.metadata[0].metadata.at("command"), "efctl record -o x.mcap");
  EXPECT_EQ(r.metadata[1].name, "config/pocket1/controller");
  EXPECT_EQ(r.metadata[1].metadata.at("yaml"), kYaml);
  EXPECT_EQ(r.metadata[1].metadata.at("pid"), "42");
  EXPECT_EQ(r.metadata[2].name, "empty");
  EXPECT_TRUE(r.metadata[2].metadata.empty());
  ASSERT_EQ(r.attachments.size(), 1u);
  const auto& a = r.attachments[0];
  EXPECT_EQ(a.name, "script.yaml");
  EXPECT_EQ(a.media_type, "application/yaml");
  EXPECT_EQ(a.log_time_ns, 1015u);
  EXPECT_EQ(a.create_time_ns, 777u);
  EXPECT_EQ(std::string(a.data.begin(), a.data.end()), kScript);
  EXPECT_EQ(a.data_size, kScript.size());
  EXPECT_NE(a.crc, 0u);
  EXPECT_TRUE(a.crc_ok);
}

std::uint64_t count_messages(const em::Reader& r, bool use_index, em::ReadReport* rep = nullptr) {
  em::ReadOptions o;
  o.use_index = use_index;
  std::uint64_t n = 0;
  const auto res = r.read([&](const em::MessageView&) { return ++n, true; }, o);
  if (rep != nullptr) *rep = res;
  return n;
}

}  // namespace

TEST(McapMetadata, RoundTripThroughTheSummaryAndByScanning) {
  const fs::path path = (temp_dir() / "md_round_trip.mcap");
  write_file_with_records(path);
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error)) << error;
  const em::FileRecords indexed = r.records();
  EXPECT_TRUE(indexed.used_index);
  EXPECT_TRUE(indexed.problems.empty());
  expect_records(indexed);
  EXPECT_EQ(count_messages(r, true), 30u) << "metadata between chunks does not disturb the message read";
  EXPECT_EQ(count_messages(r, false), 30u);

  // The summary lists them: one index record per record.
  const auto bytes = read_file(path);
  EXPECT_EQ(records_of(bytes, 0x0C).size(), 3u);
  EXPECT_EQ(records_of(bytes, 0x0D).size(), 3u);
  EXPECT_EQ(records_of(bytes, 0x09).size(), 1u);
  EXPECT_EQ(records_of(bytes, 0x0A).size(), 1u);

  // Without the summary (file cut at DataEnd) the scan finds the same records.
  const auto data_end = records_of(bytes, 0x0F);
  ASSERT_EQ(data_end.size(), 1u);
  const fs::path cut = (temp_dir() / "md_cut.mcap");
  write_file(cut, bytes, data_end[0]);
  em::Reader rc;
  ASSERT_TRUE(rc.open(cut.string(), error)) << error;
  const em::FileRecords scanned = rc.records();
  EXPECT_FALSE(scanned.used_index);
  expect_records(scanned);

  const em::Info info = r.info();
  EXPECT_EQ(info.metadata.size(), 3u);
  ASSERT_EQ(info.attachments.size(), 1u);
  EXPECT_EQ(info.attachments[0].data_size, kScript.size());
  EXPECT_EQ(info.damaged_attachments, 0u);
  EXPECT_EQ(info.status, "complete");
  const std::string text = em::format_info(info);
  EXPECT_NE(text.find("config/pocket1/controller"), std::string::npos) << text;
  EXPECT_NE(text.find("yaml: controller: ... (3 lines, " + std::to_string(kYaml.size()) + " bytes)"), std::string::npos) << text;
  EXPECT_EQ(text.find("rate_hz"), std::string::npos) << "values are cut to one line";
  EXPECT_NE(text.find("CRC ok"), std::string::npos) << text;
  const std::string full = em::format_info(info, true);
  EXPECT_NE(full.find("      rate_hz: 200\n"), std::string::npos) << full;

  // recover carries them over.
  const fs::path copy = (temp_dir() / "md_recovered.mcap");
  const auto rec = em::recover(cut.string(), copy.string());
  ASSERT_TRUE(rec.ok) << rec.error;
  em::Reader rr;
  ASSERT_TRUE(rr.open(copy.string(), error)) << error;
  const em::FileRecords recovered = rr.records();
  EXPECT_TRUE(recovered.used_index);
  expect_records(recovered);
}

TEST(McapMetadata, AttachmentCrcMismatchIsReportedNotFatal) {
  const fs::path path = (temp_dir() / "md_crc.mcap");
  write_file_with_records(path);
  auto bytes = read_file(path);
  const auto att = records_of(bytes, 0x09);
  ASSERT_EQ(att.size(), 1u);
  // Last byte of the data: the record ends with the data then the 4-byte CRC.
  const std::size_t end = att[0] + 9 + le64(bytes, att[0] + 1);
  bytes[end - 5] ^= 0x01;
  write_file(path, bytes, bytes.size());
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error)) << error;
  const em::FileRecords got = r.records();
  ASSERT_EQ(got.attachments.size(), 1u);
  EXPECT_FALSE(got.attachments[0].crc_ok);
  ASSERT_EQ(got.problems.size(), 1u);
  EXPECT_NE(got.problems[0].find("CRC mismatch"), std::string::npos) << got.problems[0];
  EXPECT_EQ(got.metadata.size(), 3u);
  const em::Info info = r.info();
  EXPECT_EQ(info.message_count, 30u);
  EXPECT_EQ(info.damaged_attachments, 1u);
  EXPECT_EQ(info.status.rfind("damaged", 0), 0u) << info.status;
  EXPECT_NE(em::format_info(info).find("CRC MISMATCH"), std::string::npos);
  // recover leaves the damaged attachment out instead of vouching for it with a fresh CRC.
  const fs::path copy = (temp_dir() / "md_crc_recovered.mcap");
  const auto rec = em::recover(path.string(), copy.string());
  ASSERT_TRUE(rec.ok) << rec.error;
  // ... and says that something was lost, so that efctl recover does not exit 0 on it.
  EXPECT_EQ(rec.input.lost_records, 1u);
  EXPECT_TRUE(rec.input.data_lost());
  em::Reader rr;
  ASSERT_TRUE(rr.open(copy.string(), error)) << error;
  EXPECT_TRUE(rr.records().attachments.empty());
  EXPECT_EQ(rr.records().metadata.size(), 3u);
}

// A damaged chunk (CRC) and a summary that points at a damaged metadata record: messages of the
// other chunks and every intact record are still read, through the existing damage paths.
TEST(McapMetadata, RecordsAreReadPastDamageElsewhere) {
  const fs::path path = (temp_dir() / "md_damage.mcap");
  write_file_with_records(path);
  auto bytes = read_file(path);
  const auto chunks = records_of(bytes, 0x06);
  ASSERT_EQ(chunks.size(), 3u);
  bytes[chunks[1] + 9 + 60] ^= 0x40;  // inside the second chunk's records
  const auto md = records_of(bytes, 0x0C);
  ASSERT_EQ(md.size(), 3u);
  bytes[md[2]] = 0x7F;  // the last metadata record's opcode: its index entry no longer matches it
  write_file(path, bytes, bytes.size());
  em::Reader r;
  std::string error;
  ASSERT_TRUE(r.open(path.string(), error)) << error;
  const em::FileRecords got = r.records();
  EXPECT_FALSE(got.used_index);
  ASSERT_FALSE(got.problems.empty());
  EXPECT_NE(got.problems[0].find("index points at damaged records"), std::string::npos) << got.problems[0];
  ASSERT_EQ(got.metadata.size(), 2u);
  EXPECT_EQ(got.metadata[1].metadata.at("yaml"), kYaml);
  ASSERT_EQ(got.attachments.size(), 1u);
  EXPECT_TRUE(got.attachments[0].crc_ok);
  for (const bool use_index : {true, false}) {
    em::ReadReport rep;
    EXPECT_EQ(count_messages(r, use_index, &rep), 20u) << use_index;
    EXPECT_EQ(rep.damaged_chunks, 1u) << use_index;
    EXPECT_EQ(rep.lost_messages, 10u) << use_index;
  }
}
