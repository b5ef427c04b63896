#include "sextant/dds/security.h"

#include <fastrtps/config.h>
#include <fcntl.h>
#include <fnmatch.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "sextant/app/child_process.h"
#include "sextant/base/error.h"
#include "sextant/dds/topics.h"

namespace sextant::dds::security {

namespace fs = std::filesystem;

namespace {

struct ToolResult {
  int status = -1;     // exit code (127: could not run), or 128 + the signal that ended it
  std::string output;  // stdout and stderr together
};

/// Runs the openssl command line (/usr/bin/openssl, else the one on PATH) with `args`, its
/// files created with mode 0600 (umask 077 in the child), and returns its status and output.
ToolResult openssl(const std::vector<std::string>& args) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("security: pipe() failed");
  app::ChildSetup setup;
  setup.program = fs::exists("/usr/bin/openssl") ? "/usr/bin/openssl" : "openssl";
  setup.argv.push_back("openssl");
  setup.argv.insert(setup.argv.end(), args.begin(), args.end());
  setup.umask = 077;
  setup.null_stdin = true;
  setup.output_fd = pipe_fds[1];
  pid_t pid = -1;
  try {
    pid = app::start_child(setup);
  } catch (const std::runtime_error& e) {
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    throw std::runtime_error(std::string("security: ") + e.what());
  }
  ::close(pipe_fds[1]);
  ToolResult result;
  std::array<char, 4096> buffer{};
  for (;;) {
    const ssize_t got = ::read(pipe_fds[0], buffer.data(), buffer.size());
    if (got > 0) {
      result.output.append(buffer.data(), static_cast<size_t>(got));
    } else if (got == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(pipe_fds[0]);
  result.status = app::wait_child(pid);
  return result;
}

void run_or_throw(const std::vector<std::string>& args, const std::string& what) {
  const ToolResult result = openssl(args);
  if (result.status != 0) {
    throw std::runtime_error("security: openssl failed to " + what + ": " + result.output);
  }
}

void write_file(const std::string& path, const std::string& text) {
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw InputError("security: cannot write " + path);
  }
  ::chmod(path.c_str(), 0600);
}

std::string xml_escape(const std::string& text) {
  std::string escaped;
  for (char c : text) {
    switch (c) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      default: escaped += c;
    }
  }
  return escaped;
}

std::string utc_time(std::chrono::system_clock::time_point t) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  ::gmtime_r(&seconds, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  return text;
}

std::string random_serial() {
  std::random_device device;
  std::ostringstream serial;
  serial << "0x" << std::hex << (device() | 0x10000000u) << device();
  return serial.str();
}

const char* kCurve = "ec_paramgen_curve:P-256";  // ECDSA P-256: what Fast DDS 2.9 signs with

void make_key(const std::string& path) {
  run_or_throw({"genpkey", "-algorithm", "EC", "-pkeyopt", kCurve, "-out", path},
               "make the key " + path);
  ::chmod(path.c_str(), 0600);
}

void make_identity(const CredentialFiles& files, const std::string& identity, int days) {
  const std::string key = files.identity_key(identity), cert = files.identity_cert(identity);
  const std::string request = files.dir + "/identities/" + identity + ".csr";
  make_key(key);
  run_or_throw({"req", "-new", "-key", key, "-subj", subject_of(identity), "-out", request},
               "make the certificate request of " + identity);
  run_or_throw({"x509", "-req", "-in", request, "-CA", files.ca_cert(), "-CAkey", files.ca_key(),
                "-set_serial", random_serial(), "-days", std::to_string(days), "-sha256",
                "-out", cert},
               "sign the certificate of " + identity);
  fs::remove(request);
}

void sign(const CredentialFiles& files, const std::string& xml, const std::string& p7s) {
  run_or_throw({"smime", "-sign", "-in", xml, "-text", "-out", p7s, "-signer", files.ca_cert(),
                "-inkey", files.ca_key()},
               "sign " + xml);
}

void require_file(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    throw InputError("security: " + path + " does not exist (make the set with `sextant "
                     "security init DIR`)");
  }
}

std::string absolute(const std::string& path) { return fs::absolute(path).lexically_normal(); }

}  // namespace

namespace {

/// The world's certificate carries one more attribute than any other identity's, chosen once
/// (the first k that does it) so that the participant key PKI-DH derives from its subject is
/// greater than that of `agent-0` .. `agent-29999` and the monitor: see handshake_prefix in
/// security.h and docs/security.md, "Handshakes at scale". Pinned by
/// CredentialSet.TheWorldAnswersEveryAgentsHandshake.
constexpr const char* kWorldUnit = "handshake replier 222795";

}  // namespace

std::string subject_of(const std::string& identity) {
  if (identity == kWorldIdentity) return "/O=Sextant/OU=" + std::string(kWorldUnit) + "/CN=world";
  return "/O=Sextant/CN=" + identity;
}
std::string rfc2253_subject_of(const std::string& identity) {
  if (identity == kWorldIdentity) return "CN=world,OU=" + std::string(kWorldUnit) + ",O=Sextant";
  return "CN=" + identity + ",O=Sextant";
}

namespace {

/// "sextant/sensing/*" from "sextant/sensing/0": the topic of every agent.
std::string every_agent(const std::string& topic_of_agent_0) {
  return topic_of_agent_0.substr(0, topic_of_agent_0.rfind('/') + 1) + "*";
}

}  // namespace

std::vector<Grant> run_grants(int agents) {
  constexpr TopicLayout kLayout = TopicLayout::kPerAgent;
  std::vector<Grant> all;
  all.push_back(
      Grant{kWorldIdentity,
            {every_agent(sensing_topic(0)), every_agent(spec_topic(0, kLayout)), kTelemetryTopic},
            {every_agent(command_topic(0, kLayout)), every_agent(status_topic(0, kLayout))}});
  all.push_back(Grant{kMonitorIdentity, {}, {kTelemetryTopic}});
  for (int i = 0; i < agents; ++i) {
    all.push_back(Grant{agent_identity(i),
                        {command_topic(i, kLayout), status_topic(i, kLayout)},
                        {sensing_topic(i), spec_topic(i, kLayout)}});
  }
  return all;
}

bool grants(const Grant& grant, const std::string& topic, bool publish) {
  for (const std::string& pattern : publish ? grant.publish : grant.subscribe) {
    if (::fnmatch(pattern.c_str(), topic.c_str(), 0) == 0) return true;
  }
  return false;
}

namespace {

std::string domains_xml(const std::string& indent) {
  return indent + "<domains><id_range><min>" + std::to_string(kFirstDomain) + "</min><max>" +
         std::to_string(kLastDomain) + "</max></id_range></domains>\n";
}

}  // namespace

std::string governance_xml(const Protection& protection) {
  auto on = [](const char* kind) { return std::string(kind) == "NONE" ? "false" : "true"; };
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<!-- Sextant run governance (docs/security.md); made by sextant security init -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_domain_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n"
      << domains_xml("      ")
      << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>" << protection.discovery
      << "</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>" << protection.liveliness
      << "</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>" << protection.rtps << "</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>" << on(protection.discovery)
      << "</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>" << on(protection.liveliness)
      << "</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>" << protection.metadata
      << "</metadata_protection_kind>\n"
         "          <data_protection_kind>" << protection.data << "</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
  return xml.str();
}

std::string permissions_xml(const Grant& grant, const std::string& not_before,
                            const std::string& not_after) {
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<!-- Sextant permissions of " << xml_escape(grant.identity)
      << " (docs/security.md); made by sextant security init -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n";
  auto topics = [&xml](const char* element, const std::vector<std::string>& names) {
    if (names.empty()) return;
    xml << "        <" << element << ">\n          <topics>\n";
    for (const std::string& name : names) {
      xml << "            <topic>" << xml_escape(name) << "</topic>\n";
    }
    xml << "          </topics>\n        </" << element << ">\n";
  };
  xml << "    <grant name=\"" << xml_escape(grant.identity) << "\">\n"
      << "      <subject_name>" << xml_escape(rfc2253_subject_of(grant.identity))
      << "</subject_name>\n"
      << "      <validity>\n        <not_before>" << not_before
      << "</not_before>\n        <not_after>" << not_after << "</not_after>\n"
      << "      </validity>\n"
      << "      <allow_rule>\n"
      << domains_xml("        ");
  topics("publish", grant.publish);
  topics("subscribe", grant.subscribe);
  xml << "      </allow_rule>\n"
      << "      <default>DENY</default>\n"
      << "    </grant>\n"
      << "  </permissions>\n</dds>\n";
  return xml.str();
}

CredentialFiles::CredentialFiles(std::string directory) : dir(std::move(directory)) {}

void create_credentials(const std::string& dir, int agents, int validity_days) {
  if (agents < 1) throw InputError("security init: --agents must be at least 1");
  const CredentialFiles files(dir);
  std::error_code error;
  fs::create_directories(dir + "/identities", error);
  if (error) throw InputError("security init: cannot create " + dir + ": " + error.message());
  ::chmod(dir.c_str(), 0700);
  ::chmod((dir + "/identities").c_str(), 0700);
  if (fs::exists(files.ca_cert()) || fs::exists(files.ca_key())) {
    throw InputError("security init: " + dir + " already holds a credential set (" +
                     files.ca_cert() + "); choose an empty directory");
  }
  make_key(files.ca_key());
  run_or_throw({"req", "-x509", "-new", "-key", files.ca_key(), "-sha256", "-days",
                std::to_string(validity_days), "-subj",
                // A name of its own: a certificate of another set's CA is then "unable to get
                // local issuer", not a signature failure under the same issuer name.
                "/O=Sextant/CN=Sextant run CA " + random_serial(),
                "-addext", "basicConstraints=critical,CA:TRUE", "-addext",
                "keyUsage=critical,keyCertSign,cRLSign,digitalSignature", "-out",
                files.ca_cert()},
               "make the CA certificate");
  std::vector<std::string> identities = {kWorldIdentity, kMonitorIdentity};
  for (int i = 0; i < agents; ++i) identities.push_back(agent_identity(i));
  for (const std::string& identity : identities) make_identity(files, identity, validity_days);

  const auto now = std::chrono::system_clock::now();
  const std::string not_before = utc_time(now - std::chrono::hours(1));
  const std::string not_after = utc_time(now + std::chrono::hours(24) * validity_days);
  write_file(dir + "/governance.xml", governance_xml());
  sign(files, dir + "/governance.xml", files.governance());
  for (const Grant& grant : run_grants(agents)) {
    const std::string xml = dir + "/identities/" + grant.identity + ".permissions.xml";
    write_file(xml, permissions_xml(grant, not_before, not_after));
    sign(files, xml, files.permissions(grant.identity));
  }
}

void add_identity(const std::string& dir, const std::string& identity, int validity_days) {
  const CredentialFiles files(dir);
  require_file(files.ca_cert());
  require_file(files.ca_key());
  make_identity(files, identity, validity_days);
}

// check_credentials: credential_check.cpp (libcrypto, in the process).

std::vector<std::pair<std::string, std::string>> participant_properties(
    const std::string& dir, const std::string& identity) {
  const CredentialFiles files(dir);
  auto uri = [](const std::string& path) { return "file://" + absolute(path); };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.ca_cert())},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.identity_cert(identity))},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(files.identity_key(identity))},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files.ca_cert())},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance())},
      {"dds.sec.access.builtin.Access-Permissions.permissions",
       uri(files.permissions(identity))},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

void remove_private_keys(const std::string& dir) {
  std::error_code error;
  fs::remove(dir + "/ca.key", error);
  for (const auto& entry : fs::directory_iterator(dir + "/identities", error)) {
    if (entry.path().extension() == ".key") fs::remove(entry.path(), error);
  }
}

bool plugins_available() {
#if HAVE_SECURITY
  return true;
#else
  return false;
#endif
}

}  // namespace sextant::dds::security
