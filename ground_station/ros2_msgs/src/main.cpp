// ef_ros2_msgs_gen OUTDIR: writes the ROS 2 package edgeflight_msgs for the IDL compiled into
// this binary into OUTDIR (the build runs it; the package is never committed).
#include <filesystem>
#include <fstream>
#include <iostream>

#include "edgeflight/introspection/type_model.hpp"
#include "edgeflight/ros2_msgs/msg_package.hpp"
#include "edgeflight/version/version.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: ef_ros2_msgs_gen OUTDIR\n";
    return 2;
  }
  namespace fs = std::filesystem;
  try {
    const auto files = edgeflight::ros2_msgs::package_files(edgeflight::introspection::builtin_registry(),
                                                            edgeflight::version::project_version());
    const fs::path out = argv[1];
    fs::remove_all(out / "msg");  // a struct removed from the IDL leaves no stale message behind
    for (const auto& f : files) {
      const fs::path p = out / f.path;
      fs::create_directories(p.parent_path());
      std::ofstream os(p, std::ios::binary);
      os << f.text;
      if (!os.flush()) throw std::runtime_error("cannot write " + p.string());
    }
  } catch (const std::exception& e) {
    std::cerr << "ef_ros2_msgs_gen: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
