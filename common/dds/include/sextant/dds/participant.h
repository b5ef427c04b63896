#pragma once
// Participants created from the XML profiles of deploy/profiles/ (docs/architecture.md, "Conventions", the network rule: the
// default profile confines everything to loopback). Entity creation failures throw; Fast DDS
// return codes are converted here, at the boundary.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "sextant/dds/join_watch.h"
#include "sextant/dds/safe_type.h"
#include "sextant/dds/topics.h"

namespace sextant::dds {

/// A DDS entity could not be created or used (not bad input: the middleware refused).
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Participant ids: fixed per role so that many processes start without port probing.
constexpr int kWorldParticipantId = 0;
inline int agent_participant_id(int agent) { return agent + 1; }
/// Observers (monitor) ask for an automatic id (-1): the participant takes the highest id of
/// kObserverIds whose two RTPS unicast ports are free, never one of a run's low ids (Fast DDS's
/// own automatic ids count from 0, so a monitor started first would take the world's id 0).
constexpr int kAutomaticParticipantId = -1;
constexpr int kFirstObserverId = 100, kLastObserverId = 119;

/// How a participant finds the others (docs/runtime.md, "Discovery"). kSimple: the RTPS simple
/// discovery, every participant announcing itself to its initial peers. kServer / kClient: Fast
/// DDS's discovery server, the world of a run being the server and every other participant
/// (agents, monitor) its client, so that a participant exchanges discovery data with the
/// server alone and the server passes on only what matches.
enum class Discovery { kSimple, kServer, kClient };

/// "simple", "server", "client"; parse_discovery throws InputError naming `field` otherwise.
const char* discovery_name(Discovery discovery);
Discovery parse_discovery(const std::string& name, const std::string& field);
/// "shared", "per-agent"; parse_topic_layout throws InputError naming `field` otherwise.
const char* topic_layout_name(TopicLayout layout);
TopicLayout parse_topic_layout(const std::string& name, const std::string& field);

/// The discovery server of a run on `domain`: its GUID prefix (Fast DDS's default server
/// prefix of id `domain`, the one `fastdds discovery -i ID` takes) and its metatraffic port, the
/// one participant id 0 (the world) has with SIMPLE discovery.
std::string discovery_server_prefix(int domain);
int discovery_server_port(int domain);

struct ParticipantOptions {
  int domain = 0;
  int participant_id = kAutomaticParticipantId;
  std::string name = "sextant";
  /// XML file with the participant profile; empty: default_profile_file().
  std::string profile_file;
  /// Profile name; empty: kDefaultProfile.
  std::string profile;
  /// >= 0: the initial peers of the profile given without a port are asked at the metatraffic
  /// ports of participant ids 0..max_peer_id only (a run knows its ids: world 0, agents 1..n),
  /// instead of the profile's maxInitialPeersRange (120) ports; -1 keeps the profile's.
  int max_peer_id = -1;
  /// DDS-Security (docs/security.md): the directory of a credential set (`sextant security
  /// init`, or the one `run --secure` makes); empty: a plain participant.
  std::string security_dir;
  /// This participant's identity in that set (identities/<identity>.pem); empty: the role's
  /// (world, monitor, agent-<i>), set by the program that makes the participant.
  std::string identity;
  /// How it discovers the others, and (kServer, kClient) the server's "ADDRESS[:PORT]": where
  /// the server listens, where its clients find it. Empty address: 127.0.0.1; no port:
  /// discovery_server_port(domain).
  Discovery discovery = Discovery::kSimple;
  std::string discovery_address;
  /// The command, status and spec topics (topics.h): shared by all agents, or one per agent
  /// (`sextant run` picks that for many agents: docs/runtime.md, "Topics"). Every process of
  /// a run must be given the same.
  TopicLayout topics = TopicLayout::kShared;
  bool secure() const { return !security_dir.empty(); }
  /// Topic layout of a run with these options: `topics`, and always per agent when secure
  /// (permissions name topics, not keys).
  TopicLayout layout() const { return secure() ? TopicLayout::kPerAgent : topics; }
};

/// The topic of the discovery server's locator primer (Participant::prime_client_locators):
/// one writer, never written.
inline const char* kLocatorPrimerTopic = "sextant/locator_primer";

/// The default profile file: profiles/loopback.xml of the data directory (app::data_dir(),
/// from deploy/profiles/), which confines every participant to loopback.
std::string default_profile_file();
/// The participant profile of that file used unless another is named.
inline const char* kDefaultProfile = "sextant_loopback";

/// Throws InputError unless the RTPS ports of participant ids 0..max_participant_id on `domain`
/// (7400 + 250 domain + 11 + 2 id at the most) fit below 65536; Fast DDS would exit otherwise.
void require_ports_fit(int domain, int max_participant_id);

/// Domain id: the CLI value when given, else SEXTANT_DOMAIN when set, else the scenario's.
/// Throws InputError for a value outside [0, 232].
int resolve_domain(std::optional<int> cli_domain, int scenario_domain);

/// One DomainParticipant with one publisher and one subscriber; owns the topics it created.
/// Readers and writers made on it must be destroyed before it (declare it first).
class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  int domain() const { return domain_; }

  /// The program's participant listener (participant discovery only; nullptr: none). The
  /// participant's own listener is a JoinWatch that passes those callbacks on: use this, not
  /// get()->set_listener(), which would replace it.
  void set_listener(eprosima::fastdds::dds::DomainParticipantListener* listener) {
    watch_.forward_to(listener);
  }
  /// What a secure participant refused so far (join_watch.h); zeros for a plain one.
  JoinCounts join_counts() const { return watch_.counts(); }

  /// The topic `name` of type PubSubType (registered on first use, as SafePubSubType: an
  /// unreadable payload is dropped, never thrown into the middleware).
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    return topic_of(name, eprosima::fastdds::dds::TypeSupport(new SafePubSubType<PubSubType>()));
  }

 private:
  /// A discovery server opens the output channels of its run's clients before any can arrive
  /// (participant.cpp says why).
  void prime_client_locators(const ParticipantOptions& options);

  eprosima::fastdds::dds::Topic* topic_of(const std::string& name,
                                          eprosima::fastdds::dds::TypeSupport type);

  JoinWatch watch_;  // declared first: it outlives the participant it listens to
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::mutex mutex_;
  int domain_ = 0;
  bool secure_ = false;
};

}  // namespace sextant::dds
