#pragma once
// Who wrote a DDS sample (sextant/base/sender.h): the one conversion from what Fast DDS hands a
// reader to the ids the world and the agents compare.

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>

#include "sextant/base/sender.h"

namespace sextant::dds {

/// The writer of a sample (SampleInfo::publication_handle, or a status's
/// last_publication_handle): its GUID, whose first bytes are its participant's GUID prefix.
WriterId writer_of(const eprosima::fastrtps::rtps::InstanceHandle_t& handle);
/// The participant of such a writer.
inline ParticipantId participant_of(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) {
  return sextant::participant_of(writer_of(handle));
}
/// A participant as discovery names it (ParticipantDiscoveryInfo: its GUID prefix).
ParticipantId participant_of(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);

}  // namespace sextant::dds
