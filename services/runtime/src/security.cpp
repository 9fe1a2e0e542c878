#include "edgeflight/runtime/security.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace edgeflight::runtime {

namespace fs = std::filesystem;

namespace {

std::string existing_file(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw std::runtime_error("--security: " + what + " '" + p.string() + "' does not exist");
  }
  if (!std::ifstream(p).good()) {
    throw std::runtime_error("--security: " + what + " '" + p.string() + "' is not readable");
  }
  // Fast DDS wants "file://" + path; an absolute path keeps it valid whatever the working directory.
  return fs::absolute(p).lexically_normal().string();
}

}  // namespace

SecurityFiles security_files(const std::string& dir_role) {
  fs::path role_dir = fs::path(dir_role);
  if (role_dir.filename().empty()) role_dir = role_dir.parent_path();  // "DIR/ROLE/"
  std::error_code ec;
  if (!fs::is_directory(role_dir, ec)) {
    throw std::runtime_error("--security: '" + dir_role + "' is not a directory (expected DIR/ROLE, e.g. out/pki/air)");
  }
  const fs::path dir = fs::absolute(role_dir).lexically_normal().parent_path();
  SecurityFiles f;
  f.identity_ca = existing_file(dir / "identity_ca.cert.pem", "identity CA certificate");
  f.permissions_ca = existing_file(dir / "permissions_ca.cert.pem", "permissions CA certificate");
  f.governance = existing_file(dir / "governance.p7s", "signed governance");
  f.certificate = existing_file(role_dir / "cert.pem", "identity certificate");
  f.private_key = existing_file(role_dir / "key.pem", "private key");
  f.permissions = existing_file(role_dir / "permissions.p7s", "signed permissions");
  return f;
}

void enable_security(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  const auto protocol = qos.wire_protocol().builtin.discovery_config.discoveryProtocol;
  const char* ds_env = std::getenv("ROS_DISCOVERY_SERVER");
  if (protocol != DiscoveryProtocol_t::SIMPLE || (ds_env != nullptr && *ds_env != '\0')) {
    throw std::runtime_error(
        "--security needs simple discovery: Fast DDS 2.9 cannot secure a discovery server or its clients "
        "(drop the discovery-server profile / ROS_DISCOVERY_SERVER, use multicast or initial peers)");
  }
  auto& p = qos.properties().properties();
  auto add = [&p](const std::string& name, const std::string& value) { p.emplace_back(name, value); };
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + files.identity_ca);
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + files.certificate);
  add("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + files.private_key);
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + files.permissions_ca);
  add("dds.sec.access.builtin.Access-Permissions.governance", "file://" + files.governance);
  add("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + files.permissions);
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace edgeflight::runtime
