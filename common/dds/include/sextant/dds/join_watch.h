#pragma once
// What a participant refused at the door (docs/security.md, "What the world and the agents
// refuse"). Under DDS-Security a participant that comes without credentials is dropped by
// Fast DDS 2.9.1 before authentication, without a word (SecurityManager::discovered_participant
// returns when the remote's security attributes do not match), and one whose authentication
// fails is only told to a participant listener. JoinWatch is every Participant's listener: it
// counts both (each remote participant once), logs them at a bounded rate, and passes the
// discovery callbacks on to the listener of the program (Participant::set_listener).

#include <atomic>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <mutex>
#include <set>
#include <string>

namespace sextant::dds {

/// Remote participants a secure participant met, each counted once (by GUID prefix).
struct JoinCounts {
  long unauthenticated = 0;        // came with no identity token: never authenticated, refused
  long failed_authentication = 0;  // authentication failed (another CA, expired, bad signature)
  long authenticated = 0;          // authenticated and authorised
};

class JoinWatch : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  /// `name`: the participant's, for the log; `secure`: whether it counts at all (a plain
  /// participant refuses nobody).
  JoinWatch(std::string name, bool secure);

  /// Discovery callbacks go on to `listener` (nullptr: to none); it must outlive its use.
  void forward_to(eprosima::fastdds::dds::DomainParticipantListener* listener);
  JoinCounts counts() const;
  /// One line with the counts (secure participants; logged when the participant goes).
  std::string summary() const;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
  void onParticipantAuthentication(
      eprosima::fastdds::dds::DomainParticipant* participant,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif

 private:
  const std::string name_;
  const bool secure_;
  std::atomic<eprosima::fastdds::dds::DomainParticipantListener*> forward_{nullptr};
  mutable std::mutex mutex_;
  std::set<std::string> unauthenticated_, failed_, authenticated_;
};

}  // namespace sextant::dds
