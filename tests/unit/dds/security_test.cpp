// The credentials of a secure run without a participant (common/dds/src/security.cpp): the
// grants say "only its own" for every agent, the XML says what docs/security.md promises, and
// a set made by openssl passes the checks that a broken one fails, naming the file.
#include "sextant/dds/security.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <chrono>

#include "sextant/base/error.h"
#include "sextant/dds/topics.h"

namespace sextant::dds::security {
namespace {

namespace fs = std::filesystem;

const Grant& grant_of(const std::vector<Grant>& grants, const std::string& identity) {
  auto it = std::find_if(grants.begin(), grants.end(),
                         [&](const Grant& g) { return g.identity == identity; });
  EXPECT_NE(it, grants.end()) << identity;
  return *it;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(RunGrants, EveryAgentWritesAndReadsOnlyItsOwnTopics) {
  constexpr int n = 5;
  constexpr TopicLayout per_agent = TopicLayout::kPerAgent;
  const std::vector<Grant> all = run_grants(n);
  ASSERT_EQ(all.size(), static_cast<size_t>(n + 2));
  for (int i = 0; i < n; ++i) {
    const Grant& g = grant_of(all, agent_identity(i));
    EXPECT_EQ(g.publish, (std::vector<std::string>{command_topic(i, per_agent),
                                                   status_topic(i, per_agent)}));
    EXPECT_EQ(g.subscribe,
              (std::vector<std::string>{sensing_topic(i), spec_topic(i, per_agent)}));
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      for (const std::string& topic : {command_topic(j, per_agent), status_topic(j, per_agent),
                                       sensing_topic(j), spec_topic(j, per_agent)}) {
        EXPECT_FALSE(grants(g, topic, true) || grants(g, topic, false))
            << agent_identity(i) << " may use " << topic;
      }
    }
    // It may not write what it reads, nor read the true poses.
    EXPECT_FALSE(grants(g, sensing_topic(i), true) || grants(g, spec_topic(i, per_agent), true));
    EXPECT_FALSE(grants(g, kTelemetryTopic, false));
  }
}

TEST(RunGrants, TheWorldServesEveryAgentAndTheMonitorReadsTelemetryOnly) {
  constexpr int n = 3;
  constexpr TopicLayout per_agent = TopicLayout::kPerAgent;
  const std::vector<Grant> all = run_grants(n);
  const Grant& world = grant_of(all, kWorldIdentity);
  for (int i : {0, 1, 2, 255}) {  // any agent: one grant of one size for every run
    EXPECT_TRUE(grants(world, sensing_topic(i), true));
    EXPECT_TRUE(grants(world, spec_topic(i, per_agent), true));
    EXPECT_TRUE(grants(world, command_topic(i, per_agent), false));
    EXPECT_TRUE(grants(world, status_topic(i, per_agent), false));
    // Never the agent's side of a topic.
    EXPECT_FALSE(grants(world, command_topic(i, per_agent), true));
    EXPECT_FALSE(grants(world, status_topic(i, per_agent), true));
    EXPECT_FALSE(grants(world, sensing_topic(i), false));
  }
  EXPECT_TRUE(grants(world, kTelemetryTopic, true));
  EXPECT_EQ(world.publish.size() + world.subscribe.size(), grant_of(run_grants(200), kWorldIdentity)
                                                               .publish.size() +
                                                           grant_of(run_grants(200), kWorldIdentity)
                                                               .subscribe.size());
  const Grant& monitor = grant_of(all, kMonitorIdentity);
  EXPECT_TRUE(monitor.publish.empty());
  EXPECT_EQ(monitor.subscribe, std::vector<std::string>{kTelemetryTopic});
}

TEST(TopicLayout, PlainRunsKeepTheSharedTopicNames) {
  EXPECT_EQ(command_topic(3, TopicLayout::kShared), kCommandTopic);
  EXPECT_EQ(status_topic(3, TopicLayout::kShared), kStatusTopic);
  EXPECT_EQ(spec_topic(3, TopicLayout::kShared), kFormationSpecTopic);
  EXPECT_EQ(command_topic(3, TopicLayout::kPerAgent), "sextant/command/3");
}

TEST(GovernanceXml, AuthenticatesEveryoneControlsEveryTopicAndEncryptsEveryPayload) {
  const std::string xml = governance_xml();
  EXPECT_NE(xml.find("<allow_unauthenticated_participants>false<"), std::string::npos);
  EXPECT_NE(xml.find("<enable_join_access_control>true<"), std::string::npos);
  // One rule, for every topic: read and write access control, encrypted payloads.
  EXPECT_EQ(count(xml, "<topic_rule>"), 1);
  EXPECT_NE(xml.find("<topic_expression>*</topic_expression>"), std::string::npos);
  EXPECT_NE(xml.find("<enable_read_access_control>true<"), std::string::npos);
  EXPECT_NE(xml.find("<enable_write_access_control>true<"), std::string::npos);
  EXPECT_NE(xml.find("<data_protection_kind>ENCRYPT<"), std::string::npos);
  // Nothing else transformed (docs/security.md, "Governance").
  for (const char* kind : {"rtps", "discovery", "liveliness", "metadata"}) {
    EXPECT_NE(xml.find(std::string("<") + kind + "_protection_kind>NONE<"), std::string::npos)
        << kind;
  }
  EXPECT_NE(xml.find("<enable_discovery_protection>false<"), std::string::npos);
  EXPECT_NE(xml.find("<enable_liveliness_protection>false<"), std::string::npos);
}

TEST(GovernanceXml, WritesTheProtectionKindsItIsGiven) {
  const std::string xml = governance_xml(Protection{"SIGN", "ENCRYPT", "SIGN", "ENCRYPT", "SIGN"});
  EXPECT_NE(xml.find("<rtps_protection_kind>SIGN<"), std::string::npos);
  EXPECT_NE(xml.find("<discovery_protection_kind>ENCRYPT<"), std::string::npos);
  EXPECT_NE(xml.find("<liveliness_protection_kind>SIGN<"), std::string::npos);
  EXPECT_NE(xml.find("<metadata_protection_kind>ENCRYPT<"), std::string::npos);
  EXPECT_NE(xml.find("<data_protection_kind>SIGN<"), std::string::npos);
  EXPECT_NE(xml.find("<enable_discovery_protection>true<"), std::string::npos);
  EXPECT_EQ(xml.find("NONE"), std::string::npos);
}

TEST(PermissionsXml, OneDenyByDefaultGrantNamedBySubjectInADocumentOfItsOwn) {
  const std::vector<Grant> all = run_grants(2);
  const std::string xml =
      permissions_xml(grant_of(all, "agent-1"), "2026-01-01T00:00:00", "2027-01-01T00:00:00");
  EXPECT_EQ(count(xml, "<grant "), 1);
  EXPECT_EQ(count(xml, "</grant>"), 1);
  EXPECT_EQ(count(xml, "<default>DENY</default>"), 1);
  EXPECT_NE(xml.find("<subject_name>CN=agent-1,O=Sextant</subject_name>"), std::string::npos);
  EXPECT_NE(xml.find("<not_after>2027-01-01T00:00:00</not_after>"), std::string::npos);
  EXPECT_NE(xml.find("<topic>sextant/command/1</topic>"), std::string::npos);
  // The monitor's grant has a subscribe rule and no publish rule.
  const std::string monitor = permissions_xml(grant_of(all, "monitor"), "a", "b");
  EXPECT_EQ(monitor.find("<publish>"), std::string::npos);
  EXPECT_NE(monitor.find("<topic>sextant/telemetry</topic>"), std::string::npos);
  EXPECT_EQ(subject_of("agent-1"), "/O=Sextant/CN=agent-1");
  // What every participant sends in its handshake stays small whatever the run's size: the
  // world's document of a 1000-agent run is that of a 2-agent run (one datagram holds 64 KB).
  EXPECT_EQ(permissions_xml(grant_of(run_grants(1000), "world"), "a", "b"),
            permissions_xml(grant_of(all, "world"), "a", "b"));
  EXPECT_LT(permissions_xml(grant_of(run_grants(1000), "agent-999"), "a", "b").size(), 2000u);
}

class CredentialSet : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() /
            ("sextant-security-test-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::remove_all(dir_);
    create_credentials(dir_, 2);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(CredentialSet, PrivateKeysAreTheUsersOnlyAndEveryRoleCanJoin) {
  const CredentialFiles files(dir_);
  struct stat info {};
  ASSERT_EQ(::stat(dir_.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0700u);
  for (const std::string& key : {files.ca_key(), files.identity_key("world"),
                                 files.identity_key("monitor"), files.identity_key("agent-1")}) {
    ASSERT_EQ(::stat(key.c_str(), &info), 0) << key;
    EXPECT_EQ(info.st_mode & 0077, 0u) << key;
  }
  for (const char* identity : {"world", "monitor", "agent-0", "agent-1"}) {
    EXPECT_NO_THROW(check_credentials(dir_, identity)) << identity;
  }
  // The signed documents carry the XML as written (smime -text), one identity's each.
  EXPECT_NE(read(files.permissions("agent-1")).find("CN=agent-1,O=Sextant"), std::string::npos);
  EXPECT_EQ(read(files.permissions("agent-1")).find("CN=agent-0,O=Sextant"), std::string::npos);
  EXPECT_THROW(create_credentials(dir_, 2), InputError);  // never over an existing set
  remove_private_keys(dir_);
  EXPECT_FALSE(fs::exists(files.ca_key()));
  EXPECT_FALSE(fs::exists(files.identity_key("agent-0")));
  EXPECT_TRUE(fs::exists(files.identity_cert("agent-0")));
}

// Fast DDS 2.9.1 keeps the final handshake message of every participant it requested the
// handshake of, in a history of at most 100 (docs/security.md, "Handshakes at scale"): the
// world, which authenticates with every agent, must be the side that answers, so its key is
// the greatest. The key of a made certificate is the key of its subject as subject_of says it,
// and the world's exceeds every agent's up to 29999 and the monitor's.
TEST_F(CredentialSet, TheWorldAnswersEveryAgentsHandshake) {
  const CredentialFiles files(dir_);
  for (const char* identity : {"world", "monitor", "agent-0", "agent-1"}) {
    EXPECT_EQ(handshake_prefix_of_certificate(files.identity_cert(identity)),
              handshake_prefix(subject_of(identity)))
        << identity;
  }
  const std::string world = handshake_prefix_of_certificate(files.identity_cert("world"));
  ASSERT_EQ(world.size(), 6u);
  EXPECT_GT(world, handshake_prefix_of_certificate(files.identity_cert("monitor")));
  int answered = 0;
  for (int i = 0; i < 30000; ++i) {
    const std::string agent = handshake_prefix(subject_of(agent_identity(i)));
    if (world > agent) ++answered;
    else ADD_FAILURE() << agent_identity(i) << " would request the world's handshake";
  }
  EXPECT_EQ(answered, 30000);
  // Without the world's attribute it would request the handshake of 204 of 256 agents.
  int requested = 0;
  for (int i = 0; i < 256; ++i) {
    requested += handshake_prefix("/O=Sextant/CN=world") <
                 handshake_prefix(subject_of(agent_identity(i)));
  }
  EXPECT_EQ(requested, 204);
  EXPECT_THROW(handshake_prefix("O=Sextant"), InputError);
  EXPECT_THROW(handshake_prefix("/O"), InputError);
}

void expect_refused(const std::string& dir, const std::string& identity,
                    const std::string& file, const std::string& reason) {
  try {
    check_credentials(dir, identity);
    ADD_FAILURE() << "accepted " << identity << " of " << dir;
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(file), std::string::npos) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << message;
  }
}

TEST_F(CredentialSet, ABrokenSetIsRefusedNamingTheFile) {
  const CredentialFiles files(dir_);
  const std::string other = dir_ + "-other";
  fs::remove_all(other);
  create_credentials(other, 2);
  const CredentialFiles theirs(other);
  // A certificate of another CA (with its own key).
  fs::copy_file(theirs.identity_cert("agent-1"), files.identity_cert("agent-1"),
                fs::copy_options::overwrite_existing);
  fs::copy_file(theirs.identity_key("agent-1"), files.identity_key("agent-1"),
                fs::copy_options::overwrite_existing);
  expect_refused(dir_, "agent-1", files.identity_cert("agent-1"), "unable to get local issuer");
  // An expired certificate of the right CA (valid for 0 days: expired a second later).
  add_identity(dir_, "agent-1", 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  expect_refused(dir_, "agent-1", files.identity_cert("agent-1"), "certificate has expired");
  // A key that is not the certificate's.
  fs::copy_file(files.identity_key("world"), files.identity_key("agent-0"),
                fs::copy_options::overwrite_existing);
  expect_refused(dir_, "agent-0", files.identity_key("agent-0"), "not the private key");
  // A missing file.
  fs::remove(files.identity_key("monitor"));
  expect_refused(dir_, "monitor", files.identity_key("monitor"), "does not exist");
  // Permissions signed by another CA.
  fs::copy_file(theirs.permissions("world"), files.permissions("world"),
                fs::copy_options::overwrite_existing);
  expect_refused(dir_, "world", files.permissions("world"), "not signed by the CA");
  // Permissions of the right CA that grant another identity (agent 0, made whole again,
  // holding the monitor's).
  add_identity(dir_, "agent-0");
  EXPECT_NO_THROW(check_credentials(dir_, "agent-0"));
  fs::copy_file(files.permissions("monitor"), files.permissions("agent-0"),
                fs::copy_options::overwrite_existing);
  expect_refused(dir_, "agent-0", files.permissions("agent-0"),
                 "grants nothing to the identity agent-0");
  fs::remove_all(other);
}

}  // namespace
}  // namespace sextant::dds::security
