// hal::CanPort on Linux SocketCAN: a raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound
// to one interface (vcan0, can0, ...). Host only. The Linux CAN headers are included by
// socketcan_port.cpp alone; this header needs none of them.
//
// Behaviour (in addition to the CanPort contract):
//  - The socket is non-blocking: send() returns tx_full when the socket buffer or the
//    device queue is full (EAGAIN / ENOBUFS), receive() returns empty when nothing is
//    queued. Use fd() with poll()/epoll to sleep until a port is readable.
//  - Loopback: the kernel loops every sent frame back to the other sockets on the same
//    interface (CAN_RAW_LOOPBACK on, so two processes on one host see each other), but
//    not to this socket (CAN_RAW_RECV_OWN_MSGS off).
//  - Filters: set_filters() installs kernel filters (CAN_RAW_FILTER); frames that do not
//    pass never reach user space. The identifier format (11/29 bit) is always compared.
//  - Error frames: all error classes are enabled (CAN_RAW_ERR_FILTER); receive() consumes
//    them and updates state() and counters(): bus-off, restarted, controller error
//    passive / back to active, RX/TX overflow, protocol errors (TX or RX side), missing
//    ACK, TX timeout, and the TEC/REC values where the driver reports them. vcan never
//    produces error frames; real controllers do (when the netdev has berr-reporting or at
//    state changes).
//  - Overrun: the kernel's per-socket drop counter (SO_RXQ_OVFL) is read with each frame;
//    when it grew, receive() returns overrun first and the frame on the next call, so the
//    report sits exactly where frames were lost. rx_lost counts the dropped frames.
//  - Bus-off: while the last error frame said bus-off, send() returns bus_off without
//    writing; the state leaves bus-off when a "restarted" (or "back to error active")
//    error frame is received. Recovery itself is the netdev's business
//    (`ip link set can0 type can restart-ms 100`).
// Cost: one system call per send()/receive() (receive: one more per error frame
// consumed, at most `max_error_frames_per_receive` per call; after that many it returns
// empty even if data frames follow, and the fd stays readable); no allocation anywhere.
// With SocketCanOptions::batch_receive, receive() reads up to `rx_batch` queued frames
// per system call (recvmmsg) and hands them out one by one; when a read returned fewer
// than rx_batch frames the queue was empty at that moment, so the receive() after the
// last of them returns empty without a system call (a frame that arrived meanwhile
// comes with the next receive()). Draining a socket then costs one call instead of n+1;
// worth it where system calls are dear (User-Mode Linux: ~20 us each). send_many()
// writes several frames with one call (sendmmsg).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/can_port.hpp"

namespace hal {

struct SocketCanOptions {
  bool loopback{true};         ///< other sockets on this host see our frames
  bool receive_own{false};     ///< this socket sees its own frames (tests only)
  bool error_frames{true};     ///< enable and classify error frames
  int receive_buffer_bytes{0}; ///< SO_RCVBUF; 0 keeps the kernel default (~200 KiB on
                               ///< current kernels, roughly 500..1000 frames)
  bool batch_receive{false};   ///< receive() reads in batches (see the file comment)
};

class SocketCanPort final : public CanPort {
 public:
  static constexpr std::size_t max_filters = 64;              ///< filter_capacity()
  static constexpr std::size_t max_interface_name = 15;       ///< IFNAMSIZ - 1
  static constexpr int max_error_frames_per_receive = 16;
  static constexpr int rx_batch = 16;  ///< frames per read with batch_receive

  SocketCanPort() noexcept = default;
  ~SocketCanPort();  ///< closes the socket
  SocketCanPort(SocketCanPort&& other) noexcept;
  SocketCanPort& operator=(SocketCanPort&& other) noexcept;

  /// Open a raw CAN socket bound to interface `ifname` (e.g. "vcan0"). Any socket this
  /// object already had is closed first. Returns:
  ///   ok, invalid_argument (null, empty or longer than max_interface_name),
  ///   no_device (no such interface, or it is not a CAN interface),
  ///   io_error (socket/setsockopt/bind failed otherwise; errno is in last_errno()).
  [[nodiscard]] CanStatus open(const char* ifname, const SocketCanOptions& options = {}) noexcept;

  /// Close the socket (idempotent). Counters and state are kept until the next open().
  void close() noexcept;

  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  /// The socket's file descriptor for poll()/epoll (readable = receive() has work), or
  /// -1 when closed. The port keeps ownership: do not close it.
  [[nodiscard]] int fd() const noexcept { return fd_; }
  /// Name given to open() ("" when never opened).
  [[nodiscard]] const char* interface_name() const noexcept { return ifname_; }
  /// errno of the last failed system call (0 if none), for diagnostics.
  [[nodiscard]] int last_errno() const noexcept { return last_errno_; }

  /// CanPort. send: ok, tx_full, bus_off, invalid_frame, not_ready (closed, or the
  /// interface is down), io_error. receive: ok, empty, overrun, not_ready, io_error.
  /// set_filters: ok, too_many_filters, invalid_argument, not_ready, io_error.
  [[nodiscard]] CanStatus send(const CanFrame& frame) noexcept override;
  [[nodiscard]] CanStatus receive(CanFrame& out) noexcept override;
  /// Send frames[0..n) in order with one system call (sendmmsg); `sent` says how many
  /// went out. Status as send() for the first frame that did not (ok if all did).
  [[nodiscard]] CanStatus send_many(std::span<const CanFrame> frames, std::size_t& sent) noexcept;
  [[nodiscard]] CanStatus set_filters(std::span<const CanFilter> filters) noexcept override;
  [[nodiscard]] std::size_t filter_capacity() const noexcept override { return max_filters; }
  [[nodiscard]] CanState state() const noexcept override { return state_; }
  [[nodiscard]] CanCounters counters() const noexcept override { return counters_; }

  /// Apply one error frame's content (what receive() does when the kernel delivers an
  /// error frame): `can_id` with the error class bits, `data` its 8 bytes, both in the
  /// kernel's <linux/can/error.h> layout. Public so the classification can be tested
  /// without a controller that produces error frames.
  void apply_error_frame(std::uint32_t can_id, const std::uint8_t (&data)[8]) noexcept;

 private:
  void set_state(CanState s) noexcept;
  /// ok when a write may be tried; else not_ready (closed) or bus_off, counted.
  CanStatus tx_ready() noexcept;
  /// A failed write (errno, or a short write): counts it and maps it to a status.
  CanStatus tx_failure(bool syscall_failed) noexcept;
  /// The next raw kernel frame (16 bytes) into `raw`: 1 got one (`len` bytes, `drops` =
  /// the SO_RXQ_OVFL value if `has_drops`), 0 nothing queued, -1 error (errno kept).
  int next_raw(unsigned char (&raw)[16], long& len, std::uint32_t& drops, bool& has_drops) noexcept;

  int fd_{-1};
  int last_errno_{0};
  std::uint32_t drops_seen_{0};  // SO_RXQ_OVFL value at the last frame
  bool pending_{false};          // a frame read after an overrun, not yet handed out
  bool overrun_pending_{false};  // a controller RX overflow error frame was seen
  CanFrame pending_frame_{};
  CanState state_{CanState::error_active};
  CanCounters counters_{};
  char ifname_[max_interface_name + 1]{};
  // batch_receive state
  bool batch_{false};
  bool drained_{false};  // the last read returned a short batch: the queue was empty
  int batch_n_{0}, batch_i_{0};
  alignas(8) unsigned char batch_raw_[rx_batch][16]{};
  long batch_len_[rx_batch]{};
  std::uint32_t batch_drops_[rx_batch]{};
  bool batch_has_drops_[rx_batch]{};
};

}  // namespace hal
