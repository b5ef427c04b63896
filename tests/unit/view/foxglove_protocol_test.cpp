// The Foxglove WebSocket protocol's messages as values (coordinator/view): what the server
// sends, byte for byte where the protocol fixes bytes, and what it makes of a client's frames.
#include "sextant/view/foxglove_protocol.h"

#include <gtest/gtest.h>

#include <cstring>

namespace sextant::view {
namespace {

std::uint64_t read_u64(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}
std::uint32_t read_u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

TEST(FoxgloveProtocol, ServerInfoNamesTheTimeCapabilityAndTheMetadata) {
  const auto info = nlohmann::json::parse(server_info("sextant view", true, {{"source", "replay"}}));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], nlohmann::json::array({"time"}));
  EXPECT_EQ(info["metadata"]["source"], "replay");
  const auto live = nlohmann::json::parse(server_info("x", false));
  EXPECT_TRUE(live["capabilities"].empty());  // nothing else: no publishing, no services
}

TEST(FoxgloveProtocol, AdvertiseCarriesEveryFieldOfAChannel) {
  Channel c{7, "/agents", "json", "foxglove.PosesInFrame", "{\"type\":\"object\"}", "jsonschema", "x"};
  const auto a = nlohmann::json::parse(advertise({c}));
  ASSERT_EQ(a["channels"].size(), 1u);
  const auto& j = a["channels"][0];
  EXPECT_EQ(j["id"], 7);
  EXPECT_EQ(j["topic"], "/agents");
  EXPECT_EQ(j["encoding"], "json");
  EXPECT_EQ(j["schemaName"], "foxglove.PosesInFrame");
  EXPECT_EQ(j["schema"], "{\"type\":\"object\"}");
  EXPECT_EQ(j["schemaEncoding"], "jsonschema");
  EXPECT_FALSE(j.contains("latest_key"));  // the server's own business
}

TEST(FoxgloveProtocol, MessageDataIsOpcodeSubscriptionTimeAndPayloadLittleEndian) {
  const std::string payload("{\"a\":1}\0z", 9);
  const std::string frame = message_data(0x01020304u, 0x1122334455667788ull, payload);
  ASSERT_EQ(frame.size(), 1u + 4u + 8u + payload.size());
  EXPECT_EQ(frame[0], 0x01);
  EXPECT_EQ(frame[1], 0x04);  // little-endian
  EXPECT_EQ(read_u32(frame, 1), 0x01020304u);
  EXPECT_EQ(read_u64(frame, 5), 0x1122334455667788ull);
  EXPECT_EQ(frame.substr(13), payload);
  const std::string time = time_frame(1234567890123ull);
  ASSERT_EQ(time.size(), 9u);
  EXPECT_EQ(time[0], 0x02);
  EXPECT_EQ(read_u64(time, 1), 1234567890123ull);
}

TEST(FoxgloveProtocol, SubscribeAndUnsubscribeParse) {
  const auto s = std::get<Subscribe>(parse_client_text(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":9,"channelId":0}]})"));
  ASSERT_EQ(s.subscriptions.size(), 2u);
  EXPECT_EQ(s.subscriptions[0].subscription_id, 0u);
  EXPECT_EQ(s.subscriptions[0].channel_id, 3u);
  EXPECT_EQ(s.subscriptions[1].subscription_id, 9u);
  const auto u = std::get<Unsubscribe>(
      parse_client_text(R"({"op":"unsubscribe","subscriptionIds":[4,5]})"));
  EXPECT_EQ(u.subscription_ids, (std::vector<std::uint32_t>{4, 5}));
}

TEST(FoxgloveProtocol, PublishingServicesAndParametersAreRefusedNotCarriedOut) {
  for (const char* op : {"advertise", "unadvertise", "setParameters", "getParameters",
                         "subscribeParameterUpdates", "fetchAsset", "subscribeConnectionGraph"}) {
    const ClientMessage m = parse_client_text(std::string("{\"op\":\"") + op + "\"}");
    ASSERT_TRUE(std::holds_alternative<Refused>(m)) << op;
    EXPECT_EQ(std::get<Refused>(m).what, op);
  }
  EXPECT_TRUE(std::holds_alternative<Refused>(parse_client_binary(std::string("\x01\0\0\0\0x", 6))));
  EXPECT_TRUE(std::holds_alternative<Refused>(parse_client_binary(std::string("\x02", 1))));
}

TEST(FoxgloveProtocol, GarbageIsAProtocolErrorThatSaysWhat) {
  const auto message = [](const std::string& text) {
    try {
      parse_client_text(text);
    } catch (const ProtocolError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("{not json").find("not JSON"), std::string::npos);
  EXPECT_NE(message("[1,2]").find("\"op\""), std::string::npos);
  EXPECT_NE(message(R"({"op":3})").find("\"op\""), std::string::npos);
  EXPECT_NE(message(R"({"op":"launch"})").find("unknown op \"launch\""), std::string::npos);
  EXPECT_NE(message(R"({"op":"subscribe"})").find("subscriptions"), std::string::npos);
  EXPECT_NE(message(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":0}]})").find("id"),
            std::string::npos);
  EXPECT_NE(message(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":0}]})")
                .find("32-bit"),
            std::string::npos);
  EXPECT_NE(message(R"({"op":"unsubscribe","subscriptionIds":["a"]})").find("unsigned"),
            std::string::npos);
  EXPECT_THROW(parse_client_binary(""), ProtocolError);
  EXPECT_THROW(parse_client_binary("\x07"), ProtocolError);
}

TEST(FoxgloveProtocol, StatusIsValidJsonEvenForBytesThatAreNotUtf8) {
  const auto s = nlohmann::json::parse(status(StatusLevel::kError, std::string("bad \xff byte")));
  EXPECT_EQ(s["op"], "status");
  EXPECT_EQ(s["level"], 2);
}

}  // namespace
}  // namespace sextant::view
