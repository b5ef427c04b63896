#include "sextant/view/foxglove_protocol.h"

#include <limits>

namespace sextant::view {

namespace {

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint32_t u32_field(const nlohmann::json& object, const char* field, const char* op) {
  const auto it = object.find(field);
  if (it == object.end() || !it->is_number_unsigned() ||
      it->get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max()) {
    throw ProtocolError(std::string(op) + ": field " + field +
                        " must be an unsigned 32-bit integer");
  }
  return it->get<std::uint32_t>();
}

const nlohmann::json& array_field(const nlohmann::json& object, const char* field,
                                  const char* op) {
  const auto it = object.find(field);
  if (it == object.end() || !it->is_array()) {
    throw ProtocolError(std::string(op) + ": field " + field + " must be an array");
  }
  return *it;
}

}  // namespace

std::string server_info(const std::string& name, bool has_time, const nlohmann::json& metadata) {
  nlohmann::json capabilities = nlohmann::json::array();
  if (has_time) capabilities.push_back("time");
  return nlohmann::json{{"op", "serverInfo"},
                        {"name", name},
                        {"capabilities", capabilities},
                        {"supportedEncodings", nlohmann::json::array()},
                        {"metadata", metadata}}
      .dump();
}

std::string advertise(const std::vector<Channel>& channels) {
  nlohmann::json list = nlohmann::json::array();
  for (const Channel& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string unadvertise(const std::vector<std::uint32_t>& channel_ids) {
  return nlohmann::json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string status(StatusLevel level, const std::string& message) {
  return nlohmann::json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string message_data(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                         std::string_view payload) {
  std::string out;
  out.reserve(13 + payload.size());
  out.push_back(static_cast<char>(0x01));
  put_u32(out, subscription_id);
  put_u64(out, log_time_ns);
  out.append(payload);
  return out;
}

std::string time_frame(std::uint64_t time_ns) {
  std::string out;
  out.push_back(static_cast<char>(0x02));
  put_u64(out, time_ns);
  return out;
}

ClientMessage parse_client_text(std::string_view text) {
  nlohmann::json message;
  try {
    message = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw ProtocolError("a text frame that is not JSON");
  }
  if (!message.is_object() || !message.contains("op") || !message["op"].is_string()) {
    throw ProtocolError("a text frame that is not a JSON object with a string \"op\"");
  }
  const std::string op = message["op"].get<std::string>();
  if (op == "subscribe") {
    Subscribe s;
    for (const nlohmann::json& item : array_field(message, "subscriptions", "subscribe")) {
      if (!item.is_object()) throw ProtocolError("subscribe: a subscription that is not an object");
      s.subscriptions.push_back(
          {u32_field(item, "id", "subscribe"), u32_field(item, "channelId", "subscribe")});
    }
    return s;
  }
  if (op == "unsubscribe") {
    Unsubscribe u;
    for (const nlohmann::json& id : array_field(message, "subscriptionIds", "unsubscribe")) {
      if (!id.is_number_unsigned() ||
          id.get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max()) {
        throw ProtocolError("unsubscribe: a subscription id that is not an unsigned integer");
      }
      u.subscription_ids.push_back(id.get<std::uint32_t>());
    }
    return u;
  }
  static const char* const kRefused[] = {
      "advertise",         "unadvertise",      "getParameters",
      "setParameters",     "subscribeParameterUpdates", "unsubscribeParameterUpdates",
      "subscribeConnectionGraph", "unsubscribeConnectionGraph", "fetchAsset"};
  for (const char* refused : kRefused) {
    if (op == refused) return Refused{op};
  }
  throw ProtocolError("unknown op \"" + op.substr(0, 64) + "\"");
}

ClientMessage parse_client_binary(std::string_view data) {
  if (data.empty()) throw ProtocolError("an empty binary frame");
  switch (static_cast<unsigned char>(data[0])) {
    case 0x01:
      return Refused{"client message data (publishing)"};
    case 0x02:
      return Refused{"service call request"};
    default:
      throw ProtocolError("a binary frame with unknown opcode " +
                          std::to_string(static_cast<unsigned char>(data[0])));
  }
}

}  // namespace sextant::view
