#pragma once
// DDS Security (Fast DDS builtin plugins PKI-DH, Access-Permissions, AES-GCM-GMAC) from one
// path, DIR/ROLE, as deploy/security/make-pki.sh lays it out:
//   DIR/identity_ca.cert.pem  DIR/permissions_ca.cert.pem  DIR/governance.p7s
//   DIR/ROLE/cert.pem  DIR/ROLE/key.pem  DIR/ROLE/permissions.p7s
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <string>

namespace edgeflight::runtime {

struct SecurityFiles {
  std::string identity_ca;
  std::string permissions_ca;
  std::string governance;
  std::string certificate;
  std::string private_key;
  std::string permissions;
};

// Resolves DIR/ROLE into the six files. Throws std::runtime_error naming the first missing or
// unreadable file (or a DIR/ROLE that is not a directory).
SecurityFiles security_files(const std::string& dir_role);

// Adds the plugin properties to `qos`. Throws std::runtime_error when the participant is set up
// for a discovery server (Fast DDS 2.9 cannot secure one: simple discovery only).
void enable_security(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace edgeflight::runtime
