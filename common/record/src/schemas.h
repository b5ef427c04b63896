#pragma once
// The JSON Schemas of the JSON channels (channels.h), as each channel's Schema carries them.
// Foxglove's types are described as far as Sextant writes them (the published schemas of
// @foxglove/schemas are what the tests validate the messages against); sextant.Errors and
// sextant.AgentStatus are Sextant's own.

#include <string>

namespace sextant::record {

std::string poses_in_frame_schema();
std::string scene_update_schema();
std::string log_schema();
std::string errors_schema();
std::string agent_status_schema();
/// The text of idl/<name>.idl ("sensing", "command"), embedded at build time (embed_idl.cmake).
const std::string& idl_text(const std::string& name);

}  // namespace sextant::record
