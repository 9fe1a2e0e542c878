// efctl export: one topic of a recording flattened to CSV (log_time_ns, publish_time_ns, then the
// type's columns as introspection derives them); the camera images of a StereoFrame topic as
// PGM/PNG files (--images), its CSV with image sizes in place of the pixels.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "edgeflight/foxglove/raw_image.hpp"
#include "edgeflight/introspection/cdr.hpp"
#include "edgeflight/introspection/print.hpp"
#include "export_images.hpp"
#include "recording.hpp"

namespace edgeflight::efctl::recording {

namespace intro = edgeflight::introspection;

namespace {

struct ExportArgs {
  std::string file;
  std::string topic;
  std::string csv;
  std::string images_dir;
  std::string format = "png";
  bool tolerate_damage = false;
};

int run_export(const ExportArgs& a) {
  if (!a.images_dir.empty()) return export_images(a.file, a.topic, a.images_dir, a.format, a.tolerate_damage);
  mcap::Reader reader;
  if (!open_recording(reader, a.file, "export")) return 1;
  std::ofstream file;
  if (!a.csv.empty()) {
    file.open(a.csv, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "efctl export: cannot write " << a.csv << "\n";
      return 1;
    }
  }
  std::ostream& out = a.csv.empty() ? std::cout : file;
  const auto& registry = intro::builtin_registry();
  std::string type, unknown_type;
  std::uint64_t rows = 0, undecodable = 0;
  std::vector<std::string> cells;
  ImageColumns image_columns;
  const mcap::ReadReport read = read_messages(reader, [&](const mcap::MessageView& m) {
    if (m.channel == nullptr || m.schema == nullptr || !topic_is(a.topic, m.channel->topic)) return true;
    if (type.empty()) {
      if (registry.find_struct(m.schema->name) == nullptr) {
        // Read on (skipping), so that the counts line covers the whole file.
        unknown_type = m.schema->name;
        return true;
      }
      type = m.schema->name;
      cells = {"log_time_ns", "publish_time_ns"};
      for (auto& c : intro::csv_columns(registry, type)) cells.push_back(std::move(c));
      image_columns = stereo_image_columns(type, cells);
      out << intro::csv_line(cells) << "\n";
    } else if (m.schema->name != type) {
      return true;  // a second type on the same topic name cannot share the columns
    }
    const auto r = intro::decode_cdr(registry, type, m.data);
    if (!r.ok) {
      ++undecodable;
      return true;
    }
    cells = {std::to_string(m.log_time_ns), std::to_string(m.publish_time_ns)};
    for (auto& c : intro::csv_cells(registry, type, r.value)) cells.push_back(std::move(c));
    replace_image_cells(image_columns, r.value, cells);
    out << intro::csv_line(cells) << "\n";
    ++rows;
    return true;
  }, "export", a.file);
  out.flush();
  const int read_rc = read_status(read, "export", a.file, a.tolerate_damage);
  if (read_rc == 1) return 1;
  if (!unknown_type.empty()) {
    std::cerr << "efctl export: " << a.topic << " holds " << unknown_type
              << ", not an EdgeFlight type (camera images: --images DIR on the StereoFrame topic)\n";
    return 1;
  }
  if (type.empty()) {
    std::cerr << "efctl export: no topic '" << a.topic << "' in " << a.file << "\n";
    return 1;
  }
  if (undecodable > 0) std::cerr << "efctl export: " << undecodable << " messages not decodable as " << type << "\n";
  if (!a.csv.empty()) {
    std::printf("exported %llu rows of %s [%s] to %s\n", static_cast<unsigned long long>(rows), a.topic.c_str(),
                type.c_str(), a.csv.c_str());
  }
  if (undecodable > 0 || !out.good()) return 1;
  return read_rc;
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* c = app.add_subcommand("export", "one topic of an MCAP recording as CSV, or a StereoFrame topic's images as files");
  c->add_option("file", a->file, "MCAP file")->required();
  c->add_option("--topic", a->topic, "topic, with or without the vehicle prefix")->required();
  c->add_option("--csv", a->csv, "CSV file to write (default: stdout)");
  c->add_option("--images", a->images_dir,
                "write each frame of a StereoFrame topic as DIR/<seq>_<stamp_ns>_left|right.<format> instead of CSV");
  c->add_option("--format", a->format, "image file format with --images: png | pgm")->capture_default_str()
      ->check(CLI::IsMember({"png", "pgm"}));
  c->add_flag("--tolerate-damage", a->tolerate_damage, "exit 0 even when damaged chunks were skipped");
  c->final_callback([a] { exit_status() = run_export(*a); });
}

}  // namespace edgeflight::efctl::recording
