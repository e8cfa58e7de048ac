// Sends N frames on an interface through hal::SocketCanPort and prints each one as
// candump -L would ("IFACE ID#DATA", "ID" 3 hex digits, 8 for extended), so a script can
// compare with what candump saw. Usage: can_send_burst IFACE N
#include <poll.h>

#include <cstdio>
#include <cstdlib>

#include "hal/linux/socketcan_port.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s IFACE N\n", argv[0]);
    return 2;
  }
  hal::SocketCanPort port;
  const hal::CanStatus s = port.open(argv[1]);
  if (s != hal::CanStatus::ok) {
    std::fprintf(stderr, "open %s: %s\n", argv[1], hal::to_string(s));
    return 1;
  }
  const long n = std::strtol(argv[2], nullptr, 10);
  for (long i = 0; i < n; ++i) {
    hal::CanFrame f;
    f.extended = (i % 3) == 2;
    f.id = f.extended ? 0x1F000000u + static_cast<std::uint32_t>(i) : 0x100u + static_cast<std::uint32_t>(i % 0x600);
    f.len = static_cast<std::uint8_t>(i % 9);
    for (std::uint8_t k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(i * 7 + k);
    hal::CanStatus r;
    while ((r = port.send(f)) == hal::CanStatus::tx_full) {
      pollfd p{port.fd(), POLLOUT, 0};
      ::poll(&p, 1, 1000);
    }
    if (r != hal::CanStatus::ok) {
      std::fprintf(stderr, "send: %s\n", hal::to_string(r));
      return 1;
    }
    std::printf(f.extended ? "%s %08X#" : "%s %03X#", argv[1], static_cast<unsigned>(f.id));
    for (std::uint8_t k = 0; k < f.len; ++k) std::printf("%02X", f.data[k]);
    std::printf("\n");
  }
  return 0;
}
