#include "export_images.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "edgeflight/dataset/image_io.hpp"
#include "edgeflight/foxglove/raw_image.hpp"
#include "recording.hpp"

namespace edgeflight::efctl::recording {

namespace fx = edgeflight::foxglove;

int export_images(const std::string& file, const std::string& topic, const std::string& dir, const std::string& format,
                  bool tolerate_damage) {
  mcap::Reader reader;
  if (!open_recording(reader, file, "export")) return 1;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::cerr << "efctl export: cannot make " << dir << ": " << ec.message() << "\n";
    return 1;
  }
  bool found = false;
  std::string other_type;
  std::uint64_t frames = 0, malformed = 0;
  std::string error;
  dataset::GrayImage img;
  char name[96];
  const mcap::ReadReport read = read_messages(reader, [&](const mcap::MessageView& m) {
    if (m.channel == nullptr || m.schema == nullptr || !topic_is(topic, m.channel->topic)) return true;
    if (m.schema->name != fx::kStereoFrameSchemaName) {
      other_type = m.schema->name;
      return true;
    }
    found = true;
    fx::StereoFrameView f;
    const char* why = nullptr;
    if (!fx::parse_stereo_frame(m.data, f, why)) {
      if (malformed++ == 0) std::cerr << "efctl export: " << m.channel->topic << ": frame skipped: " << why << "\n";
      return true;
    }
    img.width = f.width_px;
    img.height = f.height_px;
    for (std::size_t c = 0; c < fx::kCameras.size(); ++c) {
      const auto pixels = fx::camera_pixels(f, c);
      img.pixels.assign(pixels.begin(), pixels.end());
      std::snprintf(name, sizeof name, "%08u_%019llu_%.*s.%s", f.seq, static_cast<unsigned long long>(f.stamp_ns),
                    static_cast<int>(fx::kCameras[c].suffix.size()), fx::kCameras[c].suffix.data(), format.c_str());
      const std::string path = (std::filesystem::path(dir) / name).string();
      if (!(format == "pgm" ? dataset::write_pgm(path, img, error) : dataset::write_png(path, img, error))) return false;
    }
    ++frames;
    return true;
  }, "export", file);
  const int read_rc = read_status(read, "export", file, tolerate_damage);
  if (!error.empty()) {
    std::cerr << "efctl export: " << error << "\n";
    return 1;
  }
  if (read_rc == 1) return 1;
  if (!found) {
    std::cerr << "efctl export: " << file << ": no StereoFrame topic '" << topic << "'"
              << (other_type.empty() ? "" : " (it holds " + other_type + "; --images takes the StereoFrame topic)") << "\n";
    return 1;
  }
  std::printf("exported %llu frames of %s as %llu %s images to %s\n", static_cast<unsigned long long>(frames),
              topic.c_str(), static_cast<unsigned long long>(frames * fx::kCameras.size()), format.c_str(), dir.c_str());
  if (malformed > 0) {
    // Frames in the file that give no image are data lost to the export, like a damaged chunk.
    std::cerr << "efctl export: " << malformed << " frames not exported: malformed"
              << (tolerate_damage ? "" : " (exit status 3; --tolerate-damage accepts it)") << "\n";
    if (!tolerate_damage) return kExitDataLost;
  }
  return read_rc;
}

ImageColumns stereo_image_columns(const std::string& type, std::vector<std::string>& header) {
  ImageColumns c;
  if (type != fx::kStereoFrameSchemaName) return c;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "left") c.left = static_cast<int>(i);
    if (header[i] == "right") c.right = static_cast<int>(i);
  }
  if (c.left >= 0) header[static_cast<std::size_t>(c.left)] = "left_bytes";
  if (c.right >= 0) header[static_cast<std::size_t>(c.right)] = "right_bytes";
  return c;
}

void replace_image_cells(const ImageColumns& columns, const introspection::Value& value, std::vector<std::string>& cells) {
  for (const auto& [index, field] : {std::pair{columns.left, "left"}, std::pair{columns.right, "right"}}) {
    const auto* v = value.find(field);
    if (index >= 0 && static_cast<std::size_t>(index) < cells.size() && v != nullptr) {
      cells[static_cast<std::size_t>(index)] = std::to_string(v->bytes.size());
    }
  }
}

}  // namespace edgeflight::efctl::recording
