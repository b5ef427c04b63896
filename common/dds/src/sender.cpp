#include "sextant/dds/sender.h"

namespace sextant::dds {

WriterId writer_of(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) {
  // A writer's instance handle is its GUID: prefix (12 bytes), then entity id (4).
  WriterId id{};
  for (size_t k = 0; k < id.size(); ++k) id[k] = handle.value[k];
  return id;
}

ParticipantId participant_of(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  ParticipantId id{};
  for (size_t k = 0; k < id.size(); ++k) id[k] = prefix.value[k];
  return id;
}

}  // namespace sextant::dds
