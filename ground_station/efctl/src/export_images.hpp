#pragma once
// efctl export of StereoFrame topics: images as files (--images), and CSV rows whose image
// columns hold the byte counts instead of the pixels.
#include <string>
#include <vector>

#include "edgeflight/introspection/value.hpp"

namespace edgeflight::efctl::recording {

// Writes every frame of the StereoFrame topic `topic` of `file` as
// DIR/<seq>_<stamp_ns>_left.<format> and ..._right.<format> (format png or pgm, 8-bit gray).
// Returns the exit status (read_status's rules; 1 when the topic is missing or not StereoFrame,
// the folder cannot be made, a file cannot be written or a frame is malformed).
int export_images(const std::string& file, const std::string& topic, const std::string& dir, const std::string& format,
                  bool tolerate_damage);

// Positions of the image columns in a CSV header of `type` (-1: none). For StereoFrame the columns
// "left"/"right" are renamed "left_bytes"/"right_bytes" in `header`.
struct ImageColumns {
  int left = -1;
  int right = -1;
};
ImageColumns stereo_image_columns(const std::string& type, std::vector<std::string>& header);
// Replaces the image cells of one row by the images' sizes in bytes.
void replace_image_cells(const ImageColumns& columns, const introspection::Value& value, std::vector<std::string>& cells);

}  // namespace edgeflight::efctl::recording
