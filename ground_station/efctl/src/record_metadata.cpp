#include "record_metadata.hpp"

#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "NodeInfoPubSubTypes.h"
#include "edgeflight/runtime/clock.hpp"
#include "edgeflight/version/version.hpp"

namespace edgeflight::efctl::recording {

namespace {

std::string read_text(const std::string& path, const char* option) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(std::string(option) + ": '" + path + "' is not a readable file");
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  if (f) s << f.rdbuf();
  if (!f || f.bad()) throw std::runtime_error(std::string(option) + ": cannot read '" + path + "'");
  return s.str();
}

std::uint64_t mtime_ns(const std::string& path) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) return 0;
  return static_cast<std::uint64_t>(st.st_mtim.tv_sec) * 1'000'000'000ull + static_cast<std::uint64_t>(st.st_mtim.tv_nsec);
}

std::string utc_text(std::uint64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1'000'000'000ull);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03lluZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<unsigned long long>(ns / 1'000'000ull % 1000));
  return buf;
}

// This process's command line, each argument quoted the way a shell takes it back.
std::string command_line() {
  std::ifstream f("/proc/self/cmdline", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::string out;
  std::size_t at = 0;
  while (at < all.size()) {
    const std::size_t end = std::min(all.find('\0', at), all.size());
    const std::string arg = all.substr(at, end - at);
    at = end + 1;
    if (!out.empty()) out += ' ';
    if (!arg.empty() && arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+@%") ==
                            std::string::npos) {
      out += arg;
      continue;
    }
    out += '\'';
    for (const char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

std::string host_name() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) return "";
  return host;
}

std::string media_type_of(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") return "application/yaml";
  if (ext == ".json") return "application/json";
  if (ext == ".xml") return "application/xml";
  if (ext == ".txt" || ext == ".md" || ext == ".sh") return "text/plain";
  return "application/octet-stream";
}

std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

}  // namespace

void add_record_metadata_options(CLI::App& command, RecordMetadataOptions& o) {
  command.add_option("--stack", o.stack_file, "stack description file: its text goes into the 'stack' metadata record");
  command.add_option("--script", o.script_file,
                     "flight script: its text goes into the 'script' metadata record and it is attached");
  command.add_option("--attach", o.attach_files, "file to attach to the recording (repeatable)");
}

bool is_node_info_type(const std::string& dds_type) {
  static const std::string name = msg::NodeInfoPubSubType().getName();
  return dds_type == name;
}

RecordingMetadata::RecordingMetadata(const RecordMetadataOptions& o) : start_ns_(runtime::realtime_ns()) {
  fixed_.push_back({"edgeflight",
                    {{"version", version::describe("efctl")},
                     {"commit", version::commit()},
                     {"command", command_line()},
                     {"start_time", utc_text(start_ns_)},
                     {"host", host_name()}}});
  if (!o.stack_file.empty()) fixed_.push_back({"stack", {{"file", o.stack_file}, {"text", read_text(o.stack_file, "--stack")}}});
  if (!o.script_file.empty()) {
    const std::string text = read_text(o.script_file, "--script");
    fixed_.push_back({"script", {{"file", o.script_file}, {"text", text}}});
    attachments_.push_back({std::filesystem::path(o.script_file).filename().string(), "application/yaml",
                            bytes_of(text), mtime_ns(o.script_file)});
  }
  for (const auto& f : o.attach_files) {
    attachments_.push_back({std::filesystem::path(f).filename().string(), media_type_of(f),
                            bytes_of(read_text(f, "--attach")), mtime_ns(f)});
  }
}

bool RecordingMetadata::on_node_info(std::span<const std::uint8_t> cdr, mcap::Writer& writer) {
  msg::NodeInfoPubSubType support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
  std::copy(cdr.begin(), cdr.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(cdr.size());
  msg::NodeInfo info;
  bool decoded = false;
  try {
    decoded = support.deserialize(&payload, &info);
  } catch (const std::exception&) {
    decoded = false;  // fastcdr throws on a truncated buffer
  }
  if (!decoded) {
    spdlog::warn("record: a malformed NodeInfo sample ({} bytes) was ignored", cdr.size());
    return true;
  }
  const std::string vehicle = info.vehicle().to_string(), node = info.node().to_string(), host = info.host().to_string();
  const std::string identity =
      vehicle + "/" + node + "@" + host + ":" + std::to_string(info.pid()) + "#" + std::to_string(info.stamp_ns());
  std::lock_guard l(mutex_);
  for (const auto& s : seen_)
    if (s == identity) return true;
  seen_.push_back(identity);
  mcap::Metadata m = {{"yaml", info.config_yaml().to_string()},
                      {"version", info.version().to_string()},
                      {"host", host},
                      {"pid", std::to_string(info.pid())},
                      {"start_time", utc_text(info.stamp_ns())}};
  configs_.push_back({"config/" + vehicle + "/" + node, std::move(m)});
  spdlog::info("record: configuration of {}/{} (pid {} on {})", vehicle, node, info.pid(), host);
  return writer.write_metadata(configs_.back().first, configs_.back().second);
}

bool RecordingMetadata::write_to(mcap::Writer& writer) const {
  for (const auto& [name, m] : fixed_)
    if (!writer.write_metadata(name, m)) return false;
  for (const auto& a : attachments_)
    if (!writer.write_attachment(a.name, a.media_type, a.data, start_ns_, a.create_time_ns)) return false;
  std::lock_guard l(mutex_);
  for (const auto& [name, m] : configs_)
    if (!writer.write_metadata(name, m)) return false;
  return true;
}

std::size_t RecordingMetadata::processes() const {
  std::lock_guard l(mutex_);
  return configs_.size();
}

}  // namespace edgeflight::efctl::recording
