#include "edgeflight/runtime/topics.hpp"

#include <cctype>
#include <stdexcept>

namespace edgeflight::runtime {

void validate_vehicle_name(std::string_view vehicle) {
  auto fail = [&](const char* why) {
    throw std::invalid_argument("vehicle name '" + std::string(vehicle) + "' " + why +
                                " (allowed: 1-63 characters of A-Z a-z 0-9 _, starting with a letter)");
  };
  if (vehicle.empty() || vehicle.size() > 63) fail("has a bad length");
  if (!std::isalpha(static_cast<unsigned char>(vehicle.front()))) fail("does not start with a letter");
  for (char c : vehicle) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') fail("contains a character not allowed");
  }
}

std::string vehicle_topic(std::string_view vehicle, std::string_view suffix) {
  validate_vehicle_name(vehicle);
  if (suffix.empty() || suffix.front() == '/' || suffix.back() == '/') {
    throw std::invalid_argument("topic suffix '" + std::string(suffix) + "' must be non-empty without leading or trailing '/'");
  }
  return std::string(vehicle) + "/" + std::string(suffix);
}

bool split_vehicle_topic(std::string_view name, std::string& vehicle, std::string& suffix) {
  const auto slash = name.find('/');
  if (slash == std::string_view::npos || slash == 0 || slash + 1 >= name.size()) return false;
  vehicle = std::string(name.substr(0, slash));
  suffix = std::string(name.substr(slash + 1));
  return true;
}

}  // namespace edgeflight::runtime
