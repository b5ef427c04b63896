#pragma once
// Writing JSON text fast, for the messages of every recorded row (channels.cpp): numbers
// shortest round-trip exact (std::to_chars without a precision: the fewest digits that read
// back to the same double, so a reader gets the double the CSV's 17 digits give).

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

namespace sextant::record::json {

/// A finite double shortest round-trip; JSON has no NaN or infinity: null. Negative zero is
/// written -0.0: "-0" reads back as the integer 0 in readers that tell integers apart.
inline void number(std::string& out, double x) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  if (x == 0.0 && std::signbit(x)) {
    out += "-0.0";
    return;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  out.append(buffer, result.ptr);
}

template <class Int>
void integer(std::string& out, Int x) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  out.append(buffer, result.ptr);
}

/// A JSON string: quotes, backslashes and control characters escaped.
inline void string(std::string& out, std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += "\\u00";
          out += kHex[(c >> 4) & 0xF];
          out += kHex[c & 0xF];
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

/// foxglove Time / Duration: {"sec":..,"nsec":..} of ns.
inline void time(std::string& out, std::uint64_t ns) {
  out += "{\"sec\":";
  integer(out, ns / 1000000000u);
  out += ",\"nsec\":";
  integer(out, ns % 1000000000u);
  out += '}';
}

}  // namespace sextant::record::json
