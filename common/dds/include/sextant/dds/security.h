#pragma once
// DDS-Security for a run (docs/security.md): the credentials of a run (a CA, one identity per
// process role, governance and permissions signed by the CA), their checks before a
// participant is made, and the participant properties that switch Fast DDS 2.9's builtin
// plugins on (PKI-DH, Access-Permissions, AES-GCM-GMAC). The XML is generated here from the
// run's topic names (topics.h); the certificates and S/MIME signatures are made and checked
// by the openssl command line (/usr/bin/openssl), the tool a user would use to inspect or
// remake them by hand. Nothing here creates a participant.

#include <string>
#include <utility>
#include <vector>

namespace sextant::dds::security {

/// Identity names of the processes of a run (the CN of their certificates).
inline const char* kWorldIdentity = "world";
inline const char* kMonitorIdentity = "monitor";
inline std::string agent_identity(int agent) { return "agent-" + std::to_string(agent); }
/// The subject of an identity's certificate, as openssl -subj takes it, and as RFC 2253 (the
/// permissions' subject_name): `/O=Sextant/CN=<identity>`, and for the world one more
/// attribute (OU) that makes it answer every agent's handshake (handshake_prefix).
std::string subject_of(const std::string& identity);
std::string rfc2253_subject_of(const std::string& identity);

/// The first 6 bytes of the participant key Fast DDS 2.9.1's PKI-DH gives a participant of
/// this certificate subject (an openssl -subj string; PKIDH.cpp adjust_participant_key: the
/// SHA-256 of the subject's DER, shifted right by one bit under a leading 1). Of two
/// participants the one with the smaller key sends the handshake request and, once
/// authenticated, keeps its final message in a history of at most 100 (SecurityManager.cpp,
/// create_participant_stateless_message_pool) until the other leaves; with more than 100 the
/// next handshake cannot get a message and the library asserts. The world's key is the
/// greatest of a run's, so it only answers, and keeps nothing per authenticated agent
/// (docs/security.md, "Handshakes at scale"). Throws InputError for a subject libcrypto
/// cannot parse.
std::string handshake_prefix(const std::string& subject);
/// The same for the subject of the PEM certificate at `path`.
std::string handshake_prefix_of_certificate(const std::string& path);

/// What one identity may do: the topics it may write and read (exact names).
struct Grant {
  std::string identity;
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};

/// The grants of a run of `agents` agents (topic names of topics.h, secure layout): agent i
/// writes only its command and status topics and reads only its sensing and spec (exact
/// names); the world reads every agent's command and status and writes every sensing, spec and
/// the telemetry (the patterns `sextant/command/*` ..., fnmatch as Fast DDS matches them: one
/// grant of the same size for any number of agents); the monitor reads the telemetry only.
std::vector<Grant> run_grants(int agents);
/// Whether `grant` lets its identity write (`publish`) or read `topic` (fnmatch patterns).
bool grants(const Grant& grant, const std::string& topic, bool publish);

/// Domains every credential set is valid on (all Sextant allows, resolve_domain()).
constexpr int kFirstDomain = 0, kLastDomain = 232;

/// The protection kinds of a governance (NONE, SIGN or ENCRYPT): of whole RTPS messages, of
/// the discovery and liveliness builtins, and of every topic's submessages (metadata) and
/// payloads (data).
struct Protection {
  const char* rtps;
  const char* discovery;
  const char* liveliness;
  const char* metadata;
  const char* data;
};
/// What a run's governance uses: every topic's payloads encrypted (AES-GCM, a key per writer,
/// given to the readers the access control allowed), nothing else transformed. Fast DDS 2.9.1
/// enforces only payload protection on what it receives; the other kinds it applies to what it
/// sends and cost half the secure step and most of the secure start-up (docs/security.md,
/// "Governance"; the measurements: docs/performance.md, "Secure cost").
constexpr Protection kRunProtection{"NONE", "NONE", "NONE", "NONE", "ENCRYPT"};

/// governance.xml: no unauthenticated participants, join access control, and every topic with
/// read and write access control and the protection kinds of `protection`.
std::string governance_xml(const Protection& protection = kRunProtection);
/// The permissions document of one identity: its grant alone (default DENY), valid from
/// `not_before` to `not_after` (xs:dateTime, UTC). One document per identity, not one for the
/// run: every participant sends its permissions document in the authentication handshake, in
/// one message no larger than the participant's largest (64 KB; Fast DDS 2.9.1
/// SecurityManager.cpp:1061), and one document for a run of 64 agents is 64 KB
/// (docs/security.md).
std::string permissions_xml(const Grant& grant, const std::string& not_before,
                            const std::string& not_after);

/// The files of a credential set in a directory (`sextant security init DIR`):
///   ca.pem ca.key                    the CA (ca.key: only to sign more; never copied to hosts)
///   governance.xml governance.p7s    the XML and its S/MIME signature by the CA
///   identities/<name>.pem <name>.key one identity per process role
///   identities/<name>.permissions.xml <name>.permissions.p7s   its permissions, signed
struct CredentialFiles {
  explicit CredentialFiles(std::string directory);
  std::string dir;
  std::string ca_cert() const { return dir + "/ca.pem"; }
  std::string ca_key() const { return dir + "/ca.key"; }
  std::string governance() const { return dir + "/governance.p7s"; }
  std::string permissions(const std::string& identity) const {
    return dir + "/identities/" + identity + ".permissions.p7s";
  }
  std::string identity_cert(const std::string& identity) const {
    return dir + "/identities/" + identity + ".pem";
  }
  std::string identity_key(const std::string& identity) const {
    return dir + "/identities/" + identity + ".key";
  }
};

/// Makes the credential set of a run of `agents` agents in `dir` (created with mode 0700 if
/// missing; it must hold no credential set yet): the CA, the identities of the world, the
/// monitor and every agent, signed governance and permissions. Private keys get mode 0600.
/// `validity_days` bounds the certificates and permissions. Throws InputError (a file that
/// cannot be written, an existing set) or std::runtime_error (openssl failed; its output).
void create_credentials(const std::string& dir, int agents, int validity_days = 365);

/// Makes one more identity signed by the set's CA (ca.key must be there): for an identity
/// that no permissions name (tests), or to replace one's certificate and key (its permissions
/// stay).
void add_identity(const std::string& dir, const std::string& identity, int validity_days = 365);

/// Checks that `identity` can join with the set in `dir` before a participant is made (Fast
/// DDS only returns no participant): every file exists, the identity's certificate chains to
/// ca.pem and is within its validity, its key matches it, governance and its permissions carry
/// a valid signature of that CA, and the permissions name it. Throws InputError naming the
/// file and what is wrong.
void check_credentials(const std::string& dir, const std::string& identity);

/// The dds.sec.* participant properties for `identity` of the set in `dir` (absolute paths).
std::vector<std::pair<std::string, std::string>> participant_properties(
    const std::string& dir, const std::string& identity);

/// Removes the private keys of a set (the CA's and every identity's); the rest stays.
void remove_private_keys(const std::string& dir);

/// True when this Fast DDS library has the builtin security plugins compiled in.
bool plugins_available();

}  // namespace sextant::dds::security
