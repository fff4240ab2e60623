#include "ldv/drivers/visca_codec.h"

#include <cstdio>

namespace ldv::drivers::visca {

namespace {

std::uint8_t header(int address) {
  return static_cast<std::uint8_t>(0x80 | (address & 0x0F));
}

void put_nibbles(Bytes& out, unsigned value, int count) {
  for (int i = count - 1; i >= 0; --i)
    out.push_back(static_cast<std::uint8_t>((value >> (4 * i)) & 0x0F));
}

// Reads `count` nibble bytes; nullopt if any byte is above 0x0F.
std::optional<unsigned> get_nibbles(std::span<const std::uint8_t> p, std::size_t at, int count) {
  if (at + static_cast<std::size_t>(count) > p.size()) return std::nullopt;
  unsigned v = 0;
  for (int i = 0; i < count; ++i) {
    const std::uint8_t b = p[at + static_cast<std::size_t>(i)];
    if (b > 0x0F) return std::nullopt;
    v = (v << 4) | b;
  }
  return v;
}

int to_signed16(unsigned v) {
  return v >= 0x8000 ? static_cast<int>(v) - 0x10000 : static_cast<int>(v);
}

Command malformed(std::string why) {
  Command c;
  c.kind = CommandKind::malformed;
  c.problem = std::move(why);
  return c;
}

}  // namespace

Bytes encode_address_set() {
  return {0x88, 0x30, 0x01, 0xFF};
}
Bytes encode_if_clear(int address) {
  return {header(address), 0x01, 0x00, 0x01, 0xFF};
}

Bytes encode_pan_tilt_absolute(int address, int pan_speed, int tilt_speed, int pan_counts,
                               int tilt_counts) {
  Bytes out{header(address),
            0x01,
            0x06,
            0x02,
            static_cast<std::uint8_t>(pan_speed),
            static_cast<std::uint8_t>(tilt_speed)};
  put_nibbles(out, static_cast<unsigned>(pan_counts) & 0xFFFF, 4);
  put_nibbles(out, static_cast<unsigned>(tilt_counts) & 0xFFFF, 4);
  out.push_back(0xFF);
  return out;
}

Bytes encode_pan_tilt_inquiry(int address) {
  return {header(address), 0x09, 0x06, 0x12, 0xFF};
}

Bytes encode_zoom_direct(int address, int zoom) {
  Bytes out{header(address), 0x01, 0x04, 0x47};
  put_nibbles(out, static_cast<unsigned>(zoom) & 0xFFFF, 4);
  out.push_back(0xFF);
  return out;
}

Bytes encode_zoom_inquiry(int address) {
  return {header(address), 0x09, 0x04, 0x47, 0xFF};
}
Bytes encode_version_inquiry(int address) {
  return {header(address), 0x09, 0x00, 0x02, 0xFF};
}

Command decode_command(std::span<const std::uint8_t> p) {
  if (p.size() < 3) return malformed("packet shorter than 3 bytes");
  if (p.back() != 0xFF) return malformed("packet does not end with FF");
  if (p.size() > 16) return malformed("packet longer than 16 bytes");
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    if (p[i] == 0xFF) return malformed("FF inside the packet");
  if ((p[0] & 0xF0) != 0x80) return malformed("first byte is not 8x");
  Command c;
  c.address = p[0] & 0x0F;
  const auto n = p.size();
  if (p[0] == 0x88 && n == 4 && p[1] == 0x30 && p[2] == 0x01) {
    c.kind = CommandKind::address_set;
    return c;
  }
  if (c.address < 1 || c.address > 7) return malformed("address out of 1..7");
  if (n == 5 && p[1] == 0x01 && p[2] == 0x00 && p[3] == 0x01) {
    c.kind = CommandKind::if_clear;
    return c;
  }
  if (n >= 4 && p[1] == 0x01 && p[2] == 0x06 && p[3] == 0x02) {
    if (n != 15) return malformed("pan/tilt absolute needs 15 bytes");
    auto pan = get_nibbles(p, 6, 4), tilt = get_nibbles(p, 10, 4);
    if (!pan || !tilt) return malformed("pan/tilt position byte above 0F");
    // Speeds: pan 01..18, tilt 01..17 (the widest any Sony head accepts).
    if (p[4] < 0x01 || p[4] > 0x18 || p[5] < 0x01 || p[5] > 0x17)
      return malformed("pan/tilt speed outside 01..18 / 01..17");
    c.kind = CommandKind::pan_tilt_absolute;
    c.pan_speed = p[4];
    c.tilt_speed = p[5];
    c.pan_counts = to_signed16(*pan);
    c.tilt_counts = to_signed16(*tilt);
    return c;
  }
  if (n == 5 && p[1] == 0x09 && p[2] == 0x06 && p[3] == 0x12) {
    c.kind = CommandKind::pan_tilt_inquiry;
    return c;
  }
  if (n >= 4 && p[1] == 0x01 && p[2] == 0x04 && p[3] == 0x47) {
    if (n != 9) return malformed("zoom direct needs 9 bytes");
    auto z = get_nibbles(p, 4, 4);
    if (!z) return malformed("zoom position byte above 0F");
    c.kind = CommandKind::zoom_direct;
    c.zoom = static_cast<int>(*z);
    return c;
  }
  if (n == 5 && p[1] == 0x09 && p[2] == 0x04 && p[3] == 0x47) {
    c.kind = CommandKind::zoom_inquiry;
    return c;
  }
  if (n == 5 && p[1] == 0x09 && p[2] == 0x00 && p[3] == 0x02) {
    c.kind = CommandKind::version_inquiry;
    return c;
  }
  c.kind = CommandKind::unknown;
  return c;
}

Reply decode_reply(std::span<const std::uint8_t> p) {
  Reply r;
  auto bad = [&](std::string why) {
    r.kind = ReplyKind::malformed;
    r.problem = std::move(why) + " [" + hex(p) + "]";
    return r;
  };
  if (p.size() < 3) return bad("reply shorter than 3 bytes");
  if (p.back() != 0xFF) return bad("reply does not end with FF");
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    if (p[i] == 0xFF) return bad("FF inside the reply");
  if (p[0] == 0x88 && p.size() == 4 && p[1] == 0x30) {
    if (p[2] < 0x02 || p[2] > 0x08) return bad("address reply out of range");
    r.kind = ReplyKind::address_set;
    r.next_address = p[2];
    return r;
  }
  if ((p[0] & 0x8F) != 0x80 || (p[0] & 0x70) == 0) return bad("first byte is not z0 (z = 9..F)");
  r.address = ((p[0] >> 4) & 0x07);
  const std::uint8_t type = p[1] & 0xF0;
  r.socket = p[1] & 0x0F;
  switch (type) {
    case 0x40:
      if (p.size() != 3) return bad("ACK must be 3 bytes");
      r.kind = ReplyKind::ack;
      return r;
    case 0x50:
      r.kind = ReplyKind::completion;
      r.payload.assign(p.begin() + 2, p.end() - 1);
      return r;
    case 0x60:
      if (p.size() != 4) return bad("error reply must be 4 bytes");
      r.kind = ReplyKind::error;
      r.error_code = p[2];
      return r;
    default: return bad("second byte is not 4y, 5y or 6y");
  }
}

Bytes encode_ack(int address, int socket) {
  return {static_cast<std::uint8_t>(0x80 | ((address & 7) << 4)),
          static_cast<std::uint8_t>(0x40 | (socket & 0x0F)), 0xFF};
}

Bytes encode_completion(int address, int socket, std::span<const std::uint8_t> payload) {
  Bytes out{static_cast<std::uint8_t>(0x80 | ((address & 7) << 4)),
            static_cast<std::uint8_t>(0x50 | (socket & 0x0F))};
  out.insert(out.end(), payload.begin(), payload.end());
  out.push_back(0xFF);
  return out;
}

Bytes encode_error(int address, int socket, int error_code) {
  return {static_cast<std::uint8_t>(0x80 | ((address & 7) << 4)),
          static_cast<std::uint8_t>(0x60 | (socket & 0x0F)), static_cast<std::uint8_t>(error_code),
          0xFF};
}

Bytes encode_address_reply(int next_address) {
  return {0x88, 0x30, static_cast<std::uint8_t>(next_address), 0xFF};
}

Bytes encode_pan_tilt_payload(int pan_counts, int tilt_counts) {
  Bytes out;
  put_nibbles(out, static_cast<unsigned>(pan_counts) & 0xFFFF, 4);
  put_nibbles(out, static_cast<unsigned>(tilt_counts) & 0xFFFF, 4);
  return out;
}

Bytes encode_zoom_payload(int zoom) {
  Bytes out;
  put_nibbles(out, static_cast<unsigned>(zoom) & 0xFFFF, 4);
  return out;
}

Bytes encode_version_payload(int vendor, int model, int rom, int sockets) {
  return {static_cast<std::uint8_t>(vendor >> 8), static_cast<std::uint8_t>(vendor),
          static_cast<std::uint8_t>(model >> 8),  static_cast<std::uint8_t>(model),
          static_cast<std::uint8_t>(rom >> 8),    static_cast<std::uint8_t>(rom),
          static_cast<std::uint8_t>(sockets)};
}

std::optional<std::pair<int, int>> decode_pan_tilt_payload(std::span<const std::uint8_t> p) {
  if (p.size() != 8) return std::nullopt;
  auto pan = get_nibbles(p, 0, 4), tilt = get_nibbles(p, 4, 4);
  if (!pan || !tilt) return std::nullopt;
  return std::pair{to_signed16(*pan), to_signed16(*tilt)};
}

std::optional<int> decode_zoom_payload(std::span<const std::uint8_t> p) {
  if (p.size() != 4) return std::nullopt;
  auto z = get_nibbles(p, 0, 4);
  if (!z) return std::nullopt;
  return static_cast<int>(*z);
}

const char* error_name(int error_code) {
  switch (error_code) {
    case kMessageLength: return "message length error";
    case kSyntax: return "syntax error";
    case kBufferFull: return "command buffer full";
    case kCancelled: return "command cancelled";
    case kNoSocket: return "no socket (to be cancelled)";
    case kNotExecutable: return "command not executable";
    default: return "unknown error";
  }
}

Status error_status(int error_code, const std::string& context) {
  char code[8];
  std::snprintf(code, sizeof code, "%02X", error_code & 0xFF);
  const std::string msg = context + ": VISCA error " + code + " (" + error_name(error_code) + ")";
  switch (error_code) {
    case kBufferFull: return {StatusCode::busy, msg};
    case kCancelled: return {StatusCode::cancelled, msg};
    case kMessageLength:
    case kSyntax: return {StatusCode::protocol_error, msg};
    default: return {StatusCode::device_error, msg};
  }
}

Bytes encode_ip(std::uint16_t type, std::uint32_t sequence, std::span<const std::uint8_t> payload) {
  const auto len = static_cast<std::uint16_t>(payload.size());
  Bytes out{static_cast<std::uint8_t>(type >> 8),      static_cast<std::uint8_t>(type),
            static_cast<std::uint8_t>(len >> 8),       static_cast<std::uint8_t>(len),
            static_cast<std::uint8_t>(sequence >> 24), static_cast<std::uint8_t>(sequence >> 16),
            static_cast<std::uint8_t>(sequence >> 8),  static_cast<std::uint8_t>(sequence)};
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

Result<IpMessage> decode_ip(std::span<const std::uint8_t> d) {
  if (d.size() < 8)
    return Status(StatusCode::protocol_error,
                  "VISCA-IP datagram of " + std::to_string(d.size()) + " bytes (header is 8)");
  IpMessage m;
  m.type = static_cast<std::uint16_t>((d[0] << 8) | d[1]);
  const std::size_t len = static_cast<std::size_t>((d[2] << 8) | d[3]);
  m.sequence = (std::uint32_t{d[4]} << 24) | (std::uint32_t{d[5]} << 16) |
               (std::uint32_t{d[6]} << 8) | std::uint32_t{d[7]};
  if (len != d.size() - 8)
    return Status(StatusCode::protocol_error, "VISCA-IP length field " + std::to_string(len) +
                                                  " but " + std::to_string(d.size() - 8) +
                                                  " payload bytes");
  if (len > 16)
    return Status(StatusCode::protocol_error,
                  "VISCA-IP payload of " + std::to_string(len) + " bytes (max 16)");
  switch (m.type) {
    case kIpCommand:
    case kIpInquiry:
    case kIpReply:
    case kIpDeviceSetting:
    case kIpControl:
    case kIpControlReply: break;
    default: {
      char t[8];
      std::snprintf(t, sizeof t, "%04X", m.type);
      return Status(StatusCode::protocol_error, std::string("VISCA-IP unknown payload type ") + t);
    }
  }
  m.payload.assign(d.begin() + 8, d.end());
  return m;
}

Bytes encode_sequence_reset(std::uint32_t sequence) {
  const std::uint8_t payload[] = {0x01};
  return encode_ip(kIpControl, sequence, payload);
}

}  // namespace ldv::drivers::visca
