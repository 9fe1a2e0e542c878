// Metadata and Attachment records: round trip through the summary and by scanning, CRC checks,
// and reading them past damage elsewhere in the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "edgeflight/mcap/mcap.hpp"

namespace em = edgeflight::mcap;
namespace fs = std::filesystem;

namespace {

fs::path temp_path(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ef_mcap_metadata_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

std::vector<std::uint8_t> read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& p, const std::vector<std::uint8_t>& b, std::size_t n) {
  std::error_code ec;
  fs::remove(p, ec);
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(n));
}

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
  const fs::path path = temp_path("round_trip.mcap");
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
  const fs::path cut = temp_path("cut.mcap");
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
  const fs::path copy = temp_path("recovered.mcap");
  const auto rec = em::recover(cut.string(), copy.string());
  ASSERT_TRUE(rec.ok) << rec.error;
  em::Reader rr;
  ASSERT_TRUE(rr.open(copy.string(), error)) << error;
  const em::FileRecords recovered = rr.records();
  EXPECT_TRUE(recovered.used_index);
  expect_records(recovered);
}

TEST(McapMetadata, AttachmentCrcMismatchIsReportedNotFatal) {
  const fs::path path = temp_path("crc.mcap");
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
  const fs::path copy = temp_path("crc_recovered.mcap");
  const auto rec = em::recover(path.string(), copy.string());
  ASSERT_TRUE(rec.ok) << rec.error;
  em::Reader rr;
  ASSERT_TRUE(rr.open(copy.string(), error)) << error;
  EXPECT_TRUE(rr.records().attachments.empty());
  EXPECT_EQ(rr.records().metadata.size(), 3u);
}

// A damaged chunk (CRC) and a summary that points at a damaged metadata record: messages of the
// other chunks and every intact record are still read, through the existing damage paths.
TEST(McapMetadata, RecordsAreReadPastDamageElsewhere) {
  const fs::path path = temp_path("damage.mcap");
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
