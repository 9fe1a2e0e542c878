#include "edgeflight/runtime/security.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace edgeflight::runtime {
namespace {

namespace fs = std::filesystem;

class SecurityFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ef_security_files_" + std::to_string(getpid()));
    fs::create_directories(dir_ / "air");
    for (const char* f : {"identity_ca.cert.pem", "permissions_ca.cert.pem", "governance.p7s", "air/cert.pem",
                          "air/key.pem", "air/permissions.p7s"}) {
      std::ofstream(dir_ / f) << "x";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string error_of(const std::string& dir_role) {
    try {
      security_files(dir_role);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return {};
  }

  fs::path dir_;
};

TEST_F(SecurityFilesTest, ResolvesEveryFileOfTheRoleAndTheSharedOnes) {
  const auto f = security_files((dir_ / "air").string() + "/");
  EXPECT_EQ(f.identity_ca, (dir_ / "identity_ca.cert.pem").string());
  EXPECT_EQ(f.governance, (dir_ / "governance.p7s").string());
  EXPECT_EQ(f.certificate, (dir_ / "air/cert.pem").string());
  EXPECT_EQ(f.permissions, (dir_ / "air/permissions.p7s").string());
}

TEST_F(SecurityFilesTest, AMissingFileIsNamed) {
  fs::remove(dir_ / "air/key.pem");
  EXPECT_NE(error_of((dir_ / "air").string()).find((dir_ / "air/key.pem").string()), std::string::npos);
  fs::remove(dir_ / "governance.p7s");
  EXPECT_NE(error_of((dir_ / "air").string()).find("governance.p7s"), std::string::npos);
}

TEST_F(SecurityFilesTest, AnUnknownRoleIsNamed) {
  EXPECT_NE(error_of((dir_ / "pilot").string()).find("pilot' is not a directory"), std::string::npos);
}

TEST_F(SecurityFilesTest, SetsTheBuiltinPluginsWithFileUris) {
  eprosima::fastdds::dds::DomainParticipantQos q;
  enable_security(security_files((dir_ / "air").string()), q);
  auto value = [&](const std::string& name) {
    for (const auto& p : q.properties().properties()) {
      if (p.name() == name) return p.value();
    }
    return std::string("<unset>");
  };
  EXPECT_EQ(value("dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(value("dds.sec.access.plugin"), "builtin.Access-Permissions");
  EXPECT_EQ(value("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(value("dds.sec.auth.builtin.PKI-DH.private_key"), "file://" + (dir_ / "air/key.pem").string());
  EXPECT_EQ(value("dds.sec.access.builtin.Access-Permissions.governance"), "file://" + (dir_ / "governance.p7s").string());
}

TEST_F(SecurityFilesTest, RefusesADiscoveryServerClient) {
  eprosima::fastdds::dds::DomainParticipantQos q;
  q.wire_protocol().builtin.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
  EXPECT_THROW(enable_security(security_files((dir_ / "air").string()), q), std::runtime_error);
}

}  // namespace
}  // namespace edgeflight::runtime
