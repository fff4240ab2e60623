#pragma once
// The device configuration file (JSON, documented in docs/devices.md): per device whether it is
// simulated, emulated (an emulator backed by the simulator, reached through the real driver over a
// pseudo-terminal or a loopback socket) or real (the driver on a serial port or network address).
#include <cstdint>
#include <filesystem>
#include <string>

#include "ldv/devices/status.h"
#include "ldv/drivers/emulators/fault.h"
#include "ldv/drivers/link.h"
#include "ldv/drivers/visca_camera.h"

namespace ldv::drivers {

enum class DeviceMode { sim, emulated, real };
const char* to_string(DeviceMode mode);

enum class LinkKind { serial, pty, tcp, udp };
const char* to_string(LinkKind kind);

struct LinkConfig {
  LinkKind kind = LinkKind::serial;
  std::string port;  // serial device path (real serial links)
  int baud = 9600;   // serial and pty links (pty: charged on the clock)
  std::string host = "127.0.0.1";
  int net_port = 0;  // TCP/UDP port (real links; emulators pick a free one)
  LinkOptions timing;
};

struct PtuConfig {
  DeviceMode mode = DeviceMode::sim;
  LinkConfig link;
};

struct CameraConfig {
  DeviceMode mode = DeviceMode::sim;
  LinkConfig link;
  int address = 1;
  std::string video;  // real: V4L2 index/path, RTSP URL or file
  ViscaModel model;   // real: the camera's count size and ranges; emulated: count size only
  double completion_timeout_s = 10.0;
};

struct LdvConfig {
  DeviceMode mode = DeviceMode::sim;
  LinkConfig link;
  int velocity_decoder = 0;
};

struct VelocityConfig {
  DeviceMode mode = DeviceMode::sim;  // sim (also for emulated LDVs) or real (sound card / DAQ)
  std::string device = "default";
  double sample_rate_hz = 48000.0;
  int channel = 0;
};

struct DeviceConfig {
  std::string source = "<memory>";  // file name, for messages
  bool fast_clock = true;
  std::string scene;  // scene file for the simulator (sim and emulated devices)
  std::uint64_t seed = 1;
  FaultOptions faults;  // applied by every emulator
  PtuConfig ptu;
  CameraConfig camera;
  LdvConfig ldv;
  VelocityConfig velocity;

  bool needs_simulator() const;
};

// Errors name the file and the field: "devices.json: ptu.link: 'usb' is not serial, pty, tcp or
// udp".
Result<DeviceConfig> parse_device_config(const std::string& json_text,
                                         const std::string& source = "<memory>");
Result<DeviceConfig> load_device_config(const std::filesystem::path& file);

}  // namespace ldv::drivers
