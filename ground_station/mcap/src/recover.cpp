#include <sys/stat.h>

#include <algorithm>
#include <cstdio>

#include "edgeflight/mcap/mcap.hpp"

namespace edgeflight::mcap {

RecoverResult recover(const std::string& in_path, const std::string& out_path, const WriterOptions& options) {
  RecoverResult result;
  struct stat a{}, b{};
  if (::stat(in_path.c_str(), &a) == 0 && ::stat(out_path.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
      a.st_ino == b.st_ino) {
    result.error = "recover: output " + out_path + " is the input file";
    return result;
  }
  Reader reader;
  if (!reader.open(in_path, result.error)) return result;
  Writer writer;
  if (!writer.open(out_path, options)) {
    result.error = writer.error();
    return result;
  }
  std::map<std::uint16_t, std::uint16_t> schema_map, channel_map;
  auto map_schema = [&](std::uint16_t id) -> std::uint16_t {
    if (id == 0) return 0;
    const auto found = schema_map.find(id);
    if (found != schema_map.end()) return found->second;
    const auto s = reader.schemas().find(id);
    if (s == reader.schemas().end()) return 0;
    return schema_map[id] = writer.add_schema(s->second.name, s->second.encoding, s->second.data);
  };
  auto map_channel = [&](const ChannelRecord& c) -> std::uint16_t {
    const auto found = channel_map.find(c.id);
    if (found != channel_map.end()) return found->second;
    return channel_map[c.id] = writer.add_channel(map_schema(c.schema_id), c.topic, c.message_encoding, c.metadata);
  };
  bool write_ok = true;
  ReadOptions ro;
  ro.log_time_order = true;  // the copy comes out in log-time order, whatever order the input had
  result.input = reader.read([&](const MessageView& v) {
    const std::uint16_t ch = map_channel(*v.channel);
    write_ok = ch != 0 && writer.write(ch, v.sequence, v.log_time_ns, v.publish_time_ns, v.data);
    return write_ok;
  }, ro);
  // Channels that never carried a message are kept too: they document what was subscribed.
  for (const auto& [id, c] : reader.channels())
    if (write_ok) write_ok = map_channel(c) != 0;
  // Metadata and attachments go along; a damaged attachment is left out rather than given a
  // fresh CRC that would vouch for damaged bytes.
  const FileRecords records = reader.records();
  for (const auto& p : records.problems) result.input.problems.push_back(p);
  for (const auto& md : records.metadata)
    if (write_ok) write_ok = writer.write_metadata(md.name, md.metadata);
  for (const auto& att : records.attachments) {
    if (!att.crc_ok) {
      result.input.problems.push_back("attachment '" + att.name + "' is damaged: not copied");
      ++result.input.lost_records;
      continue;
    }
    if (write_ok) write_ok = writer.write_attachment(att.name, att.media_type, att.data, att.log_time_ns, att.create_time_ns);
  }
  if (!writer.close() || !write_ok) {
    result.error = writer.error().empty() ? "recover: writing failed" : writer.error();
    return result;
  }
  result.ok = true;
  return result;
}

namespace {

std::string human_bytes(std::uint64_t n) {
  char buf[32];
  if (n < 1024) std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(n));
  else if (n < (1u << 20)) std::snprintf(buf, sizeof buf, "%.1f KiB", static_cast<double>(n) / 1024.0);
  else if (n < (1ull << 30)) std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(n) / 1048576.0);
  else std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(n) / 1073741824.0);
  return buf;
}

// A value on one line: its first line, cut, and how much more there is.
std::string one_line(const std::string& v) {
  constexpr std::size_t kMax = 60;
  const std::size_t nl = v.find('\n');
  std::string first = v.substr(0, std::min(nl, kMax));
  if (first.size() == v.size()) return first;
  const auto lines = static_cast<std::size_t>(std::count(v.begin(), v.end(), '\n')) + (v.back() == '\n' ? 0 : 1);
  return first + " ... (" + (lines > 1 ? std::to_string(lines) + " lines, " : std::string()) + std::to_string(v.size()) +
         " bytes)";
}

}  // namespace

std::string format_metadata(const Info& info, bool full) {
  std::string out = "metadata:    " + std::to_string(info.metadata.size()) + "\n";
  for (const auto& md : info.metadata) {
    out += "  " + md.name + "\n";
    for (const auto& [k, v] : md.metadata) {
      if (!full) {
        out += "    " + k + ": " + one_line(v) + "\n";
        continue;
      }
      if (v.find('\n') == std::string::npos) {
        out += "    " + k + ": " + v + "\n";
        continue;
      }
      // Multi-line values (YAML, scripts) in full, indented under their key.
      out += "    " + k + ": |\n";
      std::size_t at = 0;
      while (at < v.size()) {
        const std::size_t nl = std::min(v.find('\n', at), v.size());
        out += "      " + v.substr(at, nl - at) + "\n";
        at = nl + 1;
      }
    }
  }
  out += "attachments: " + std::to_string(info.attachments.size()) + "\n";
  char line[512];
  for (const auto& a : info.attachments) {
    std::snprintf(line, sizeof line, "  %-32s %-24s %10s  %s\n", a.name.c_str(), a.media_type.c_str(),
                  human_bytes(a.data_size).c_str(), a.crc == 0 ? "no CRC" : a.crc_ok ? "CRC ok" : "CRC MISMATCH");
    out += line;
  }
  return out;
}

std::string format_info(const Info& info, bool full_metadata) {
  std::string out;
  char line[512];
  auto add = [&](const char* key, const std::string& value) {
    std::snprintf(line, sizeof line, "%-12s %s\n", key, value.c_str());
    out += line;
  };
  if (!info.ok) {
    add("error:", info.error);
    return out;
  }
  add("status:", info.status);
  if (!info.verified && !info.error.empty()) add("problem:", info.error);
  add("size:", human_bytes(info.file_size));
  if (!info.library.empty()) add("library:", info.library);
  if (!info.profile.empty()) add("profile:", info.profile);
  add("messages:", std::to_string(info.message_count));
  std::string chunks = std::to_string(info.chunk_count);
  if (!info.compression.empty()) {
    chunks += " (";
    bool first = true;
    for (const auto& [name, n] : info.compression) {
      chunks += (first ? "" : ", ") + name + ": " + std::to_string(n);
      first = false;
    }
    chunks += ")";
  }
  if (info.damaged_chunks > 0) chunks += ", " + std::to_string(info.damaged_chunks) + " damaged";
  add("chunks:", chunks);
  if (info.verified) {
    std::string lost = std::to_string(info.lost_messages);
    if (info.lost_uncounted) lost += (info.lost_messages > 0 ? " and more" : "") + std::string(" (an unknown number)");
    add("lost:", lost + (info.lost_messages > 0 || info.lost_uncounted ? " messages unreadable" : " (every chunk checked)"));
  }
  for (const auto& p : info.problems) add("problem:", p);
  if (info.uncompressed_bytes > 0) {
    std::snprintf(line, sizeof line, "%s -> %s (%.1f%%)", human_bytes(info.uncompressed_bytes).c_str(),
                  human_bytes(info.compressed_bytes).c_str(),
                  100.0 * static_cast<double>(info.compressed_bytes) / static_cast<double>(info.uncompressed_bytes));
    add("compressed:", line);
  }
  std::snprintf(line, sizeof line, "%.3f s (log time %.9f .. %.9f s)", info.duration_s,
                static_cast<double>(info.start_time_ns) * 1e-9, static_cast<double>(info.end_time_ns) * 1e-9);
  add("duration:", line);
  add("topics:", std::to_string(info.topics.size()));
  for (const auto& t : info.topics) {
    std::snprintf(line, sizeof line, "  %-40s %-36s %8llu msgs %9.2f Hz", t.topic.c_str(), t.schema_name.c_str(),
                  static_cast<unsigned long long>(t.count), t.rate_hz);
    out += line;
    if (!t.metadata.empty()) {
      out += "  [";
      bool first = true;
      for (const auto& [k, v] : t.metadata) {
        out += (first ? "" : ", ") + k + "=" + v;
        first = false;
      }
      out += "]";
    }
    out += "\n";
  }
  return out + format_metadata(info, full_metadata);
}

}  // namespace edgeflight::mcap
