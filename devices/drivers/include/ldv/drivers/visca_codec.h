#pragma once
// Sony VISCA (NOTES section 7): pure encode/decode of the packets a PTZ camera driver and its
// emulator exchange, over serial (packets end with FF) and over IP (UDP with an 8-byte header).
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "ldv/devices/status.h"
#include "ldv/drivers/transport.h"

namespace ldv::drivers::visca {

inline constexpr std::uint8_t kTerminator = 0xFF;

// ---- controller -> camera ----
Bytes encode_address_set();          // 88 30 01 FF
Bytes encode_if_clear(int address);  // 8x 01 00 01 FF
// 8x 01 06 02 VV WW 0Y0Y0Y0Y 0Z0Z0Z0Z FF; positions are signed 16-bit counts.
Bytes encode_pan_tilt_absolute(int address, int pan_speed, int tilt_speed, int pan_counts,
                               int tilt_counts);
Bytes encode_pan_tilt_inquiry(int address);       // 8x 09 06 12 FF
Bytes encode_zoom_direct(int address, int zoom);  // 8x 01 04 47 0p 0q 0r 0s FF
Bytes encode_zoom_inquiry(int address);           // 8x 09 04 47 FF
Bytes encode_version_inquiry(int address);        // 8x 09 00 02 FF

enum class CommandKind {
  address_set,
  if_clear,
  pan_tilt_absolute,
  pan_tilt_inquiry,
  zoom_direct,
  zoom_inquiry,
  version_inquiry,
  unknown,    // well-formed packet we do not implement
  malformed,  // bad header, missing FF, data nibble above 0x0F
};

struct Command {
  CommandKind kind = CommandKind::malformed;
  int address = 0;  // 1..7, 8 for broadcast
  int pan_speed = 0, tilt_speed = 0;
  int pan_counts = 0, tilt_counts = 0;
  int zoom = 0;
  std::string problem;  // why it is malformed
};
Command decode_command(std::span<const std::uint8_t> packet);

// ---- camera -> controller ----
enum class ReplyKind { ack, completion, error, address_set, malformed };

// Error codes of the z0 6y EE FF reply.
enum ErrorCode : std::uint8_t {
  kMessageLength = 0x01,
  kSyntax = 0x02,
  kBufferFull = 0x03,
  kCancelled = 0x04,
  kNoSocket = 0x05,
  kNotExecutable = 0x41,
};

struct Reply {
  ReplyKind kind = ReplyKind::malformed;
  int address = 0;  // replying camera (z = address + 8)
  int socket = 0;
  int error_code = 0;
  Bytes payload;         // completion data between 5y and FF (inquiry answers)
  int next_address = 0;  // address_set reply: the address the next device would take
  std::string problem;
};
Reply decode_reply(std::span<const std::uint8_t> packet);

Bytes encode_ack(int address, int socket);
Bytes encode_completion(int address, int socket, std::span<const std::uint8_t> payload = {});
Bytes encode_error(int address, int socket, int error_code);
Bytes encode_address_reply(int next_address);  // 88 30 0n FF
// Inquiry payloads.
Bytes encode_pan_tilt_payload(int pan_counts, int tilt_counts);  // 0w0w0w0w 0z0z0z0z
Bytes encode_zoom_payload(int zoom);                             // 0p0q0r0s
Bytes encode_version_payload(int vendor, int model, int rom, int sockets);
std::optional<std::pair<int, int>> decode_pan_tilt_payload(std::span<const std::uint8_t> p);
std::optional<int> decode_zoom_payload(std::span<const std::uint8_t> p);

// An error reply as a Status: buffer full -> busy, cancelled -> cancelled, syntax and length ->
// protocol_error (we sent something the camera did not parse), not executable -> device_error.
Status error_status(int error_code, const std::string& context);
const char* error_name(int error_code);

// ---- VISCA over IP (UDP 52381) ----
enum PayloadType : std::uint16_t {
  kIpCommand = 0x0100,
  kIpInquiry = 0x0110,
  kIpReply = 0x0111,
  kIpDeviceSetting = 0x0120,
  kIpControl = 0x0200,
  kIpControlReply = 0x0201,
};

struct IpMessage {
  std::uint16_t type = 0;
  std::uint32_t sequence = 0;
  Bytes payload;
};
// type (2) | payload length (2) | sequence (4), big-endian, then the payload.
Bytes encode_ip(std::uint16_t type, std::uint32_t sequence, std::span<const std::uint8_t> payload);
// protocol_error if shorter than 8 bytes or the length field does not match.
Result<IpMessage> decode_ip(std::span<const std::uint8_t> datagram);
// Control command 01: reset the sequence number (reply: control reply 01).
Bytes encode_sequence_reset(std::uint32_t sequence = 0);
// Control reply errors: 0F 01 abnormal sequence number, 0F 02 abnormal message type.
inline constexpr std::uint8_t kIpErrSequence = 0x01, kIpErrMessage = 0x02;

}  // namespace ldv::drivers::visca
