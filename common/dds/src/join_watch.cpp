#include "sextant/dds/join_watch.h"

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <spdlog/spdlog.h>

#include <sstream>
#include <utility>

#include "sextant/app/log.h"

namespace sextant::dds {

namespace {

template <class Prefix>
std::string text_of(const Prefix& prefix) {
  std::ostringstream out;
  out << prefix;
  return out.str();
}

}  // namespace

JoinWatch::JoinWatch(std::string name, bool secure) : name_(std::move(name)), secure_(secure) {}

void JoinWatch::forward_to(eprosima::fastdds::dds::DomainParticipantListener* listener) {
  forward_.store(listener);
}

JoinCounts JoinWatch::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  JoinCounts c;
  c.unauthenticated = static_cast<long>(unauthenticated_.size());
  c.failed_authentication = static_cast<long>(failed_.size());
  c.authenticated = static_cast<long>(authenticated_.size());
  return c;
}

std::string JoinWatch::summary() const {
  const JoinCounts c = counts();
  return "security: " + name_ + " refused " + std::to_string(c.unauthenticated) +
         " participants without credentials and " + std::to_string(c.failed_authentication) +
         " whose authentication failed; " + std::to_string(c.authenticated) + " authenticated";
}

void JoinWatch::on_participant_discovery(
    eprosima::fastdds::dds::DomainParticipant* participant,
    eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
#if HAVE_SECURITY
  // A participant without DDS-Security announces no identity token: under a governance that
  // allows no unauthenticated participants Fast DDS matches nothing of it (it is told of the
  // participant, then drops it before authentication), so this is where it is refused.
  if (secure_ && info.status == Status::DISCOVERED_PARTICIPANT &&
      info.info.identity_token_.class_id().empty()) {
    const std::string prefix = text_of(info.info.m_guid.guidPrefix);
    long count = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (unauthenticated_.insert(prefix).second)
        count = static_cast<long>(unauthenticated_.size());
    }
    if (count > 0 && app::worth_logging(static_cast<std::uint64_t>(count))) {
      spdlog::warn(
          "security: {} refused participant {} ('{}'): it has no credentials ({} so "
          "far)",
          name_, prefix, info.info.m_participantName.to_string(), count);
    }
  }
#else
  (void)Status::DISCOVERED_PARTICIPANT;
#endif
  if (auto* next = forward_.load()) next->on_participant_discovery(participant, std::move(info));
}

#if HAVE_SECURITY
void JoinWatch::onParticipantAuthentication(
    eprosima::fastdds::dds::DomainParticipant*,
    eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
  const std::string prefix = text_of(info.guid.guidPrefix);
  const bool failed = info.status == Status::UNAUTHORIZED_PARTICIPANT;
  long count = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // A participant without credentials may be failed by the authentication plugin too (when
    // its security attributes match ours): it was counted as such already.
    if (failed && unauthenticated_.count(prefix) != 0) return;
    auto& seen = failed ? failed_ : authenticated_;
    if (seen.insert(prefix).second) count = static_cast<long>(seen.size());
  }
  if (failed && count > 0 && app::worth_logging(static_cast<std::uint64_t>(count))) {
    spdlog::warn("security: {} refused participant {}: its authentication failed ({} so far)",
                 name_, prefix, count);
  }
}
#endif

}  // namespace sextant::dds
