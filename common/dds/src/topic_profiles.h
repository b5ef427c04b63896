#pragma once
// The topic QoS profiles built into sextant::dds: deploy/profiles/topics.xml as a string
// (topic_profiles.cpp is written from it at configure time, in the build tree).

#include <string>

namespace sextant::dds {

const std::string& builtin_topic_profiles();

}  // namespace sextant::dds
