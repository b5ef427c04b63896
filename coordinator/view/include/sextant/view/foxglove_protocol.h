#pragma once
// The Foxglove WebSocket protocol, subprotocol `foxglove.websocket.v1` (its specification is
// the file spec.md under docs of github.com/foxglove/ws-protocol), server side, as values: no
// sockets here, so every message the server sends and every client message it parses is
// tested alone.
//
// Text frames are JSON objects with an "op"; binary frames start with a one-byte opcode and
// little-endian integers. Sextant's view is read-only: it advertises channels, takes
// subscriptions and sends message data and time; client publishing, service calls and
// parameters are refused with a status message that says so (never carried out).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sextant::view {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// A channel as advertised: the MCAP channel's topic and message encoding, its schema's name,
/// encoding and text (a JSON schema for `json`, the IDL text for `cdr`).
struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // message encoding: json, cdr
  std::string schema_name;      // foxglove.PosesInFrame, sextant.msg.Telemetry, ...
  std::string schema;           // the schema text
  std::string schema_encoding;  // jsonschema, omgidl
  /// The server keeps each channel's latest messages for new subscribers and seeks: those of
  /// its latest log time, or, with a key (a top-level JSON field such as "agent" of /status),
  /// the latest message of every value of the key. Not advertised.
  std::string latest_key;
};

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

// Server -> client, text frames.
std::string server_info(const std::string& name, bool has_time,
                        const nlohmann::json& metadata = nlohmann::json::object());
std::string advertise(const std::vector<Channel>& channels);
std::string unadvertise(const std::vector<std::uint32_t>& channel_ids);
std::string status(StatusLevel level, const std::string& message);

// Server -> client, binary frames: opcode 0x01 message data (subscription id u32, log time u64
// in ns, payload), 0x02 time (u64 ns).
std::string message_data(std::uint32_t subscription_id, std::uint64_t log_time_ns,
                         std::string_view payload);
std::string time_frame(std::uint64_t time_ns);

/// A client message the protocol does not allow (unparsable JSON, unknown op, wrong fields):
/// the server answers with a status and closes the connection.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Subscribe {
  struct Item {
    std::uint32_t subscription_id = 0;
    std::uint32_t channel_id = 0;
  };
  std::vector<Item> subscriptions;
};
struct Unsubscribe {
  std::vector<std::uint32_t> subscription_ids;
};
/// A well-formed request this read-only server refuses (client advertise/publish, service
/// call, parameters, ...): `what` names it for the status message.
struct Refused {
  std::string what;
};
using ClientMessage = std::variant<Subscribe, Unsubscribe, Refused>;

/// Parses one text frame of a client; throws ProtocolError naming what is wrong.
ClientMessage parse_client_text(std::string_view text);
/// Parses one binary frame of a client: the protocol's binary client ops are publishing (0x01)
/// and service calls (0x02), both Refused; anything else throws ProtocolError.
ClientMessage parse_client_binary(std::string_view data);

}  // namespace sextant::view
