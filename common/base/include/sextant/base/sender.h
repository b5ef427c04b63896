#pragma once
// Who wrote a sample, as the middleware names it, without the middleware: a writer's GUID, whose
// first kParticipantBytes are its participant's GUID prefix. A sample is trusted for what it
// says only if its writer belongs to the participant that owns that role in the run
// (docs/security.md); sextant::dds::writer_of turns a DDS instance handle into a WriterId.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace sextant {

constexpr std::size_t kParticipantBytes = 12;
using WriterId = std::array<std::uint8_t, 16>;
using ParticipantId = std::array<std::uint8_t, kParticipantBytes>;

/// The participant a writer belongs to (its GUID prefix).
inline ParticipantId participant_of(const WriterId& writer) {
  ParticipantId participant{};
  std::copy_n(writer.begin(), participant.size(), participant.begin());
  return participant;
}

/// Whether two writers belong to one participant.
inline bool same_participant(const WriterId& a, const WriterId& b) {
  return participant_of(a) == participant_of(b);
}

}  // namespace sextant
