#include "sextant/dds/participant.h"

#include <arpa/inet.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <sextant/msg/commandPubSubTypes.h>
#include <fastrtps/utils/IPLocator.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "sextant/app/files.h"
#include "sextant/base/error.h"
#include "sextant/base/rtps_ports.h"
#include "sextant/dds/security.h"

namespace sextant::dds {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastdds::dds::DomainParticipantQos;

namespace {

/// Loads each profile file once per process (Fast DDS keeps them in a global registry).
void load_profiles_once(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(file) != 0) return;
  if (!std::filesystem::exists(file)) {
    throw InputError("DDS profile file " + file + " does not exist");
  }
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) !=
      ReturnCode_t::RETCODE_OK) {
    throw InputError("DDS profile file " + file + " could not be parsed (see the log above)");
  }
  loaded.insert(file);
}

}  // namespace

std::string default_profile_file() { return app::data_file("profiles/loopback.xml").string(); }

namespace {

bool udp_port_free(long port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_ANY);
  address.sin_port = htons(static_cast<uint16_t>(port));
  const bool free = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  ::close(fd);
  return free;
}

/// The highest observer id whose metatraffic and user unicast ports (Fast DDS defaults:
/// 7400 + 250 domain + 10 / 11 + 2 id) are free now; -1 (Fast DDS picks) if none is.
int free_observer_id(int domain) {
  for (int id = kLastObserverId; id >= kFirstObserverId; --id) {
    const long port = rtps::metatraffic_unicast_port(domain, id);
    if (rtps::user_unicast_port(domain, id) > rtps::kLargestPort) continue;
    if (udp_port_free(port) && udp_port_free(rtps::user_unicast_port(domain, id))) return id;
  }
  return kAutomaticParticipantId;
}

}  // namespace

void require_ports_fit(int domain, int max_participant_id) {
  const long port = rtps::user_unicast_port(domain, max_participant_id);
  if (port > rtps::kLargestPort) {
    throw InputError("domain " + std::to_string(domain) + " has no RTPS ports for participant id " +
                     std::to_string(max_participant_id) + " (port " + std::to_string(port) +
                     " > 65535): use a lower domain id or fewer agents");
  }
}

int resolve_domain(std::optional<int> cli_domain, int scenario_domain) {
  int domain = scenario_domain;
  std::string source = "the scenario's runtime.domain";
  if (cli_domain) {
    domain = *cli_domain;
    source = "--domain";
  } else if (const char* env = std::getenv("SEXTANT_DOMAIN"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long value = std::strtol(env, &end, 10);
    if (*end != '\0') throw InputError(std::string("SEXTANT_DOMAIN: not an integer: ") + env);
    domain = static_cast<int>(value);
    source = "SEXTANT_DOMAIN";
  }
  // 232 is the largest domain id whose ports (7400 + 250 d + ...) fit below 65536.
  if (domain < 0 || domain > 232) {
    throw InputError(source + ": domain id " + std::to_string(domain) + " is outside [0, 232]");
  }
  return domain;
}

const char* discovery_name(Discovery discovery) {
  switch (discovery) {
    case Discovery::kSimple: return "simple";
    case Discovery::kServer: return "server";
    case Discovery::kClient: return "client";
  }
  return "simple";
}

Discovery parse_discovery(const std::string& name, const std::string& field) {
  for (Discovery d : {Discovery::kSimple, Discovery::kServer, Discovery::kClient}) {
    if (name == discovery_name(d)) return d;
  }
  throw InputError(field + ": unknown discovery '" + name + "' (simple, server, client)");
}

const char* topic_layout_name(TopicLayout layout) {
  return layout == TopicLayout::kPerAgent ? "per-agent" : "shared";
}

TopicLayout parse_topic_layout(const std::string& name, const std::string& field) {
  for (TopicLayout t : {TopicLayout::kShared, TopicLayout::kPerAgent}) {
    if (name == topic_layout_name(t)) return t;
  }
  throw InputError(field + ": unknown topic layout '" + name + "' (shared, per-agent)");
}

namespace {

/// Fast DDS's default server prefix of id `domain` (the one `fastdds discovery -i ID` takes).
eprosima::fastrtps::rtps::GuidPrefix_t server_guid_prefix(int domain) {
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;
  eprosima::fastdds::rtps::get_server_client_default_guidPrefix(domain, prefix);
  return prefix;
}

}  // namespace

std::string discovery_server_prefix(int domain) {
  std::ostringstream out;
  out << server_guid_prefix(domain);
  return out.str();
}

int discovery_server_port(int domain) {
  return static_cast<int>(rtps::metatraffic_unicast_port(domain, kWorldParticipantId));
}

namespace {

/// "ADDRESS[:PORT]" of the discovery server as a UDPv4 locator (defaults in participant.h).
eprosima::fastrtps::rtps::Locator_t server_locator(const std::string& text, int domain) {
  using eprosima::fastrtps::rtps::IPLocator;
  std::string address = text.empty() ? "127.0.0.1" : text;
  long port = discovery_server_port(domain);
  if (const size_t colon = address.find(':'); colon != std::string::npos) {
    const std::string digits = address.substr(colon + 1);
    char* end = nullptr;
    port = std::strtol(digits.c_str(), &end, 10);
    if (digits.empty() || *end != '\0' || port < 1 || port > 65535) {
      throw InputError("--discovery-address " + text + ": the port is no number in [1, 65535]");
    }
    address.resize(colon);
  }
  in_addr parsed{};
  if (::inet_pton(AF_INET, address.c_str(), &parsed) != 1) {
    throw InputError("--discovery-address " + text + ": '" + address +
                     "' is no IPv4 address (A.B.C.D)");
  }
  eprosima::fastrtps::rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(locator, address);
  locator.port = static_cast<uint32_t>(port);
  return locator;
}

/// Turns `qos` into the discovery server of its run or a client of it.
void apply_discovery(const ParticipantOptions& options, DomainParticipantQos& qos) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  auto& builtin = qos.wire_protocol().builtin;
  const auto locator = server_locator(options.discovery_address, options.domain);
  const eprosima::fastrtps::rtps::GuidPrefix_t prefix = server_guid_prefix(options.domain);
  builtin.initialPeersList.clear();  // a server needs none, a client has its server
  if (options.discovery == Discovery::kServer) {
    builtin.discovery_config.discoveryProtocol = DiscoveryProtocol_t::SERVER;
    qos.wire_protocol().prefix = prefix;
    builtin.metatrafficUnicastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(locator);
  } else {
    builtin.discovery_config.discoveryProtocol = DiscoveryProtocol_t::CLIENT;
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    server.guidPrefix = prefix;
    server.metatrafficUnicastLocatorList.push_back(locator);
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
}

}  // namespace

Participant::Participant(const ParticipantOptions& options)
    : watch_(options.name, options.secure()), domain_(options.domain) {
  const std::string file =
      options.profile_file.empty() ? default_profile_file() : options.profile_file;
  const std::string profile = options.profile.empty() ? kDefaultProfile : options.profile;
  load_profiles_once(file);
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw InputError("DDS profile '" + profile + "' not found in " + file);
  }
  require_ports_fit(options.domain, std::max(options.participant_id, options.max_peer_id));
  qos.name(options.name);
  qos.wire_protocol().participant_id = options.participant_id == kAutomaticParticipantId
                                           ? free_observer_id(options.domain)
                                           : options.participant_id;
  if (options.max_peer_id >= 0) {
    // Every participant announces itself to every initial peer port, 10 times at start-up and
    // then every lease announcement: with 120 ports per peer address and 33 processes that is
    // some 40000 datagrams in the first half second, nearly all to ports nobody listens on.
    eprosima::fastrtps::rtps::LocatorList_t peers;
    for (const auto& locator : qos.wire_protocol().builtin.initialPeersList) {
      if (locator.port != 0) {
        peers.push_back(locator);
        continue;
      }
      for (int id = 0; id <= options.max_peer_id; ++id) {
        auto peer = locator;
        peer.port = qos.wire_protocol().port.getUnicastPort(static_cast<uint32_t>(options.domain),
                                                            static_cast<uint32_t>(id));
        peers.push_back(peer);
      }
    }
    qos.wire_protocol().builtin.initialPeersList = peers;
  }
  if (options.discovery != Discovery::kSimple) apply_discovery(options, qos);
  if (options.secure()) {
    if (options.discovery != Discovery::kSimple) {
      // Fast DDS 2.9.1's PDPServer never authenticates a client, and the RTPS protection of
      // its announcements asserts in SecurityManager::encode_rtps_message (docs/security.md).
      throw InputError(std::string("--discovery ") + discovery_name(options.discovery) +
                       " with --secure: Fast DDS 2.9's discovery server does not carry "
                       "DDS-Security; a secure participant discovers by simple");
    }
    if (options.identity.empty()) {
      throw InputError("security: --secure " + options.security_dir + " needs an identity");
    }
    if (!security::plugins_available()) {
      throw InputError("security: this Fast DDS library has no DDS-Security plugins");
    }
    // Fast DDS returns no participant for any bad credential and only logs why: check the
    // files first, so that the message names the one that is wrong.
    security::check_credentials(options.security_dir, options.identity);
    for (const auto& [name, value] :
         security::participant_properties(options.security_dir, options.identity)) {
      qos.properties().properties().emplace_back(name, value);
    }
  }
  participant_ = factory->create_participant(options.domain, qos, &watch_,
                                             eprosima::fastdds::dds::StatusMask::none());
  if (participant_ == nullptr && options.secure()) {
    throw InputError("security: Fast DDS refused the credentials of identity " +
                     options.identity + " in " + options.security_dir + " (see the log above)");
  }
  if (participant_ == nullptr) {
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(options.domain) +
                   " with profile " + profile + " (participant id " +
                   std::to_string(options.participant_id) + " already taken on this host?)");
  }
  publisher_ = participant_->create_publisher(eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    factory->delete_participant(participant_);
    throw DdsError("cannot create a publisher or subscriber");
  }
  secure_ = options.secure();
  if (options.discovery == Discovery::kServer && options.max_peer_id > 0 && !options.secure()) {
    prime_client_locators(options);
  }
  spdlog::debug("participant '{}' id {} on domain {} (profile {} from {}, discovery {}){}",
                options.name, options.participant_id, options.domain, profile, file,
                discovery_name(options.discovery),
                options.secure() ? " secure as " + options.identity : std::string());
}

void Participant::prime_client_locators(const ParticipantOptions& options) {
  // A discovery server of Fast DDS 2.9.1 announces itself to every client of its discovery
  // database from its event thread (PDPServer::announceParticipantState, PDPServer.cpp:755-767)
  // through the UDP transport, whose statistics asserts that the destination locator has an
  // output channel (OutputTrafficManager::set_statistics_message_data, assert at
  // OutputTrafficManager.hpp:87). A new client's channel is opened only when the server's
  // discovery writer matches it, possibly after its first announcement to that client: the
  // server aborted in 11 of 200 runs of 64 agents at the load of a shared machine. A writer's
  // remote locators get their output channels when the writer is made
  // (RTPSParticipantImpl::createSendResources), and a locator's channel is opened once: so a
  // writer that is never written, made before any client can arrive, with the metatraffic
  // locators of the run's client participant ids on this host (1..max_peer_id, 127.0.0.1 in the
  // loopback profile), opens them all up front. Clients on other hosts (docs/runtime.md,
  // "Across hosts") have addresses this participant cannot know; there the race remains.
  namespace rtps_ns = eprosima::fastrtps::rtps;
  eprosima::fastdds::dds::DataWriterQos qos = eprosima::fastdds::dds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = eprosima::fastdds::dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = eprosima::fastdds::dds::VOLATILE_DURABILITY_QOS;
  qos.data_sharing().off();  // no pool in /dev/shm for a writer that never writes
  for (int id = 1; id <= options.max_peer_id; ++id) {
    rtps_ns::Locator_t locator;
    locator.kind = LOCATOR_KIND_UDPv4;
    rtps_ns::IPLocator::setIPv4(locator, "127.0.0.1");
    locator.port = static_cast<uint32_t>(rtps::metatraffic_unicast_port(options.domain, id));
    qos.endpoint().remote_locator_list.push_back(locator);
  }
  auto* writer = publisher_->create_datawriter(topic<msg::CommandPubSubType>(kLocatorPrimerTopic),
                                               qos, nullptr);
  if (writer == nullptr) throw DdsError("cannot create the discovery server's locator primer");
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
  if (secure_) spdlog::info("{}", watch_.summary());
}

eprosima::fastdds::dds::Topic* Participant::topic_of(const std::string& name,
                                                     eprosima::fastdds::dds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty()) {
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot register type " + type_name);
    }
  }
  auto* topic =
      participant_->create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw DdsError("cannot create topic " + name + " of type " + type_name);
  topics_[name] = topic;
  return topic;
}

}  // namespace sextant::dds
