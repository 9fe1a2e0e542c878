// hw_bridge: the camera / IMU source of one vehicle — simulator, recorded dataset or V4L2 camera.
#include "edgeflight/hw_bridge/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hw_bridge: stereo frames, IMU and ground truth from a simulator, a dataset or a camera"};
  edgeflight::hw_bridge::Commands commands;
  commands.add_to(app);
  return edgeflight::runtime::run_main("hw_bridge", argc, argv, app, commands.common(), [&] { return commands.run(); });
}
