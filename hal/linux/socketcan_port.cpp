// SocketCAN adapter: the only file of the project that includes the Linux CAN headers.
#include "hal/linux/socketcan_port.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

namespace hal {

namespace {

constexpr std::uint32_t eff_flag = CAN_EFF_FLAG;
constexpr std::uint32_t rtr_flag = CAN_RTR_FLAG;
constexpr std::uint32_t err_flag = CAN_ERR_FLAG;

can_frame to_kernel(const CanFrame& f) noexcept {
  can_frame k{};
  k.can_id = f.id | (f.extended ? eff_flag : 0u) | (f.remote ? rtr_flag : 0u);
  k.len = f.len;
  std::memcpy(k.data, f.data.data(), CanFrame::max_len);
  return k;
}

CanFrame from_kernel(const can_frame& k) noexcept {
  CanFrame f;
  f.extended = (k.can_id & eff_flag) != 0u;
  f.remote = (k.can_id & rtr_flag) != 0u;
  f.id = k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.len = k.len <= CanFrame::max_len ? k.len : CanFrame::max_len;
  std::memcpy(f.data.data(), k.data, CanFrame::max_len);
  return f;
}

bool set_opt(int fd, int level, int name, const void* value, socklen_t len, int& err) noexcept {
  if (::setsockopt(fd, level, name, value, len) == 0) return true;
  err = errno;
  return false;
}

}  // namespace

SocketCanPort::~SocketCanPort() { close(); }

SocketCanPort::SocketCanPort(SocketCanPort&& other) noexcept { *this = static_cast<SocketCanPort&&>(other); }

SocketCanPort& SocketCanPort::operator=(SocketCanPort&& other) noexcept {
  if (this == &other) return *this;
  close();
  fd_ = other.fd_;
  last_errno_ = other.last_errno_;
  drops_seen_ = other.drops_seen_;
  pending_ = other.pending_;
  overrun_pending_ = other.overrun_pending_;
  pending_frame_ = other.pending_frame_;
  state_ = other.state_;
  counters_ = other.counters_;
  std::memcpy(ifname_, other.ifname_, sizeof ifname_);
  batch_ = other.batch_;
  drained_ = other.drained_;
  batch_n_ = other.batch_n_;
  batch_i_ = other.batch_i_;
  std::memcpy(batch_raw_, other.batch_raw_, sizeof batch_raw_);
  std::memcpy(batch_len_, other.batch_len_, sizeof batch_len_);
  std::memcpy(batch_drops_, other.batch_drops_, sizeof batch_drops_);
  std::memcpy(batch_has_drops_, other.batch_has_drops_, sizeof batch_has_drops_);
  other.fd_ = -1;
  other.batch_n_ = other.batch_i_ = 0;
  return *this;
}

CanStatus SocketCanPort::open(const char* ifname, const SocketCanOptions& options) noexcept {
  close();
  if (ifname == nullptr) return CanStatus::invalid_argument;
  const std::size_t n = ::strnlen(ifname, max_interface_name + 1);
  if (n == 0 || n > max_interface_name) return CanStatus::invalid_argument;

  state_ = CanState::error_active;
  counters_ = CanCounters{};
  drops_seen_ = 0;
  pending_ = false;
  overrun_pending_ = false;
  std::memcpy(ifname_, ifname, n);
  ifname_[n] = '\0';

  const unsigned index = ::if_nametoindex(ifname_);
  if (index == 0) {
    last_errno_ = errno;
    return CanStatus::no_device;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    last_errno_ = errno;
    return CanStatus::io_error;
  }
  int err = 0;
  batch_ = options.batch_receive;
  batch_n_ = batch_i_ = 0;
  drained_ = false;
  const int loopback = options.loopback ? 1 : 0;
  const int own = options.receive_own ? 1 : 0;
  const int one = 1;
  const can_err_mask_t err_mask = options.error_frames ? CAN_ERR_MASK : 0u;
  bool ok = set_opt(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loopback, sizeof loopback, err) &&
            set_opt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, err) &&
            set_opt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask, err) &&
            set_opt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one, err);
  if (ok && options.receive_buffer_bytes > 0) {
    ok = set_opt(fd, SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes, sizeof options.receive_buffer_bytes, err);
  }
  if (ok) {
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    // sockaddr_can is the documented argument type of bind() for PF_CAN.
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      err = errno;
      ok = false;
      if (err == ENODEV || err == ENXIO) {  // vanished, or not a CAN interface
        ::close(fd);
        last_errno_ = err;
        return CanStatus::no_device;
      }
    }
  }
  if (!ok) {
    ::close(fd);
    last_errno_ = err;
    return CanStatus::io_error;
  }
  fd_ = fd;
  last_errno_ = 0;
  return CanStatus::ok;
}

void SocketCanPort::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

CanStatus SocketCanPort::send(const CanFrame& frame) noexcept {
  if (!is_valid(frame)) return CanStatus::invalid_frame;
  if (const CanStatus r = tx_ready(); r != CanStatus::ok) return r;
  const can_frame k = to_kernel(frame);
  const ssize_t n = ::write(fd_, &k, sizeof k);
  if (n == static_cast<ssize_t>(sizeof k)) {
    ++counters_.tx_frames;
    return CanStatus::ok;
  }
  return tx_failure(n < 0);
}

CanStatus SocketCanPort::receive(CanFrame& out) noexcept {
  if (pending_) {
    pending_ = false;
    out = pending_frame_;
    ++counters_.rx_frames;
    return CanStatus::ok;
  }
  if (overrun_pending_) {
    overrun_pending_ = false;
    ++counters_.overruns;
    return CanStatus::overrun;
  }
  if (fd_ < 0) return CanStatus::not_ready;

  for (int i = 0; i < max_error_frames_per_receive; ++i) {
    can_frame k{};
    unsigned char raw[16];
    long n = 0;
    std::uint32_t drops = 0;
    bool has_drops = false;
    const int got = next_raw(raw, n, drops, has_drops);
    if (got == 0) return CanStatus::empty;
    if (got < 0) {
      last_errno_ = errno;
      if (errno == ENETDOWN) return CanStatus::not_ready;
      return CanStatus::io_error;
    }
    if (n != static_cast<long>(sizeof k)) {  // CAN FD frame on an FD interface: not ours
      ++counters_.rx_errors;
      continue;
    }
    std::memcpy(&k, raw, sizeof k);
    if (has_drops && drops != drops_seen_) {
      counters_.rx_lost += drops - drops_seen_;  // the kernel counter wraps like ours
      drops_seen_ = drops;
      overrun_pending_ = true;
    }
    if ((k.can_id & err_flag) != 0u) {
      std::uint8_t data[8];
      std::memcpy(data, k.data, sizeof data);
      apply_error_frame(k.can_id, data);
      if (overrun_pending_) {
        overrun_pending_ = false;
        ++counters_.overruns;
        return CanStatus::overrun;
      }
      continue;
    }
    const CanFrame f = from_kernel(k);
    if (overrun_pending_) {  // frames were lost before this one: report that first
      overrun_pending_ = false;
      pending_ = true;
      pending_frame_ = f;
      ++counters_.overruns;
      return CanStatus::overrun;
    }
    out = f;
    ++counters_.rx_frames;
    return CanStatus::ok;
  }
  return CanStatus::empty;  // only error frames were queued; they were all applied
}

CanStatus SocketCanPort::tx_ready() noexcept {
  if (fd_ < 0 || state_ == CanState::bus_off) {
    ++counters_.tx_errors;
    return fd_ < 0 ? CanStatus::not_ready : CanStatus::bus_off;
  }
  return CanStatus::ok;
}

CanStatus SocketCanPort::tx_failure(bool syscall_failed) noexcept {
  const int err = syscall_failed ? errno : EIO;  // EIO: a short write
  last_errno_ = err;
  if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
    ++counters_.tx_would_block;
    return CanStatus::tx_full;
  }
  ++counters_.tx_errors;
  if (err == ENETDOWN || err == ENXIO || err == ENODEV) return CanStatus::not_ready;
  return CanStatus::io_error;
}

static_assert(sizeof(can_frame) == 16, "raw frame buffers are 16 bytes");

int SocketCanPort::next_raw(unsigned char (&raw)[16], long& len, std::uint32_t& drops, bool& has_drops) noexcept {
  auto parse = [](msghdr& msg, std::uint32_t& d, bool& has) {
    has = false;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::memcpy(&d, CMSG_DATA(c), sizeof d);
        has = true;
      }
    }
  };
  if (!batch_) {
    iovec iov{raw, sizeof raw};
    alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(std::uint32_t))> control{};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    for (;;) {
      const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
        return -1;
      }
      len = n;
      parse(msg, drops, has_drops);
      return 1;
    }
  }
  if (batch_i_ == batch_n_) {
    if (drained_) {  // the last read found the queue empty after its frames
      drained_ = false;
      return 0;
    }
    mmsghdr m[rx_batch]{};
    iovec iov[rx_batch];
    alignas(cmsghdr) char control[rx_batch][CMSG_SPACE(sizeof(std::uint32_t))]{};
    for (int i = 0; i < rx_batch; ++i) {
      iov[i] = iovec{batch_raw_[i], sizeof batch_raw_[i]};
      m[i].msg_hdr.msg_iov = &iov[i];
      m[i].msg_hdr.msg_iovlen = 1;
      m[i].msg_hdr.msg_control = control[i];
      m[i].msg_hdr.msg_controllen = sizeof control[i];
    }
    int r = 0;
    do {
      r = ::recvmmsg(fd_, m, rx_batch, MSG_DONTWAIT, nullptr);
    } while (r < 0 && errno == EINTR);
    if (r < 0) return (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : -1;
    for (int i = 0; i < r; ++i) {
      batch_len_[i] = static_cast<long>(m[i].msg_len);
      parse(m[i].msg_hdr, batch_drops_[i], batch_has_drops_[i]);
    }
    batch_n_ = r;
    batch_i_ = 0;
    drained_ = r < rx_batch;
    if (r == 0) {
      drained_ = false;
      return 0;
    }
  }
  const int i = batch_i_++;
  std::memcpy(raw, batch_raw_[i], sizeof raw);
  len = batch_len_[i];
  drops = batch_drops_[i];
  has_drops = batch_has_drops_[i];
  return 1;
}

CanStatus SocketCanPort::send_many(std::span<const CanFrame> frames, std::size_t& sent) noexcept {
  sent = 0;
  constexpr std::size_t chunk = 32;
  while (sent < frames.size()) {
    const std::size_t n = std::min(chunk, frames.size() - sent);
    if (!is_valid(frames[sent])) return CanStatus::invalid_frame;
    if (const CanStatus r = tx_ready(); r != CanStatus::ok) return r;
    can_frame k[chunk];
    iovec iov[chunk];
    mmsghdr m[chunk]{};
    std::size_t valid = 0;
    for (; valid < n && is_valid(frames[sent + valid]); ++valid) {
      k[valid] = to_kernel(frames[sent + valid]);
      iov[valid] = iovec{&k[valid], sizeof k[valid]};
      m[valid].msg_hdr.msg_iov = &iov[valid];
      m[valid].msg_hdr.msg_iovlen = 1;
    }
    int r = 0;
    do {
      r = ::sendmmsg(fd_, m, static_cast<unsigned>(valid), MSG_DONTWAIT);
    } while (r < 0 && errno == EINTR);
    if (r > 0) {
      sent += static_cast<std::size_t>(r);
      counters_.tx_frames += static_cast<std::uint32_t>(r);
      if (static_cast<std::size_t>(r) < valid) continue;  // the rest: again (reports the error)
      if (valid < n) return CanStatus::invalid_frame;
      continue;
    }
    return tx_failure(r < 0);
  }
  return CanStatus::ok;
}

CanStatus SocketCanPort::set_filters(std::span<const CanFilter> filters) noexcept {
  if (filters.size() > max_filters) return CanStatus::too_many_filters;
  std::array<can_filter, max_filters> k{};
  for (std::size_t i = 0; i < filters.size(); ++i) {
    const CanFilter& f = filters[i];
    const std::uint32_t lim = f.extended ? CanFrame::ext_id_mask : CanFrame::std_id_mask;
    if ((f.id & ~lim) != 0u || (f.mask & ~lim) != 0u) return CanStatus::invalid_argument;
    // EFF flag in the mask: the identifier format is compared; RTR is not.
    k[i].can_id = f.id | (f.extended ? eff_flag : 0u);
    k[i].can_mask = f.mask | eff_flag;
  }
  if (fd_ < 0) return CanStatus::not_ready;
  std::size_t n = filters.size();
  if (n == 0) {  // an empty CAN_RAW_FILTER means "receive nothing": install accept-all
    k[0].can_id = 0;
    k[0].can_mask = 0;
    n = 1;
  }
  int err = 0;
  if (!set_opt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(), static_cast<socklen_t>(n * sizeof(can_filter)), err)) {
    last_errno_ = err;
    return CanStatus::io_error;
  }
  return CanStatus::ok;
}

void SocketCanPort::set_state(CanState s) noexcept {
  if (s == CanState::bus_off && state_ != CanState::bus_off) ++counters_.bus_off_events;
  state_ = s;
}

void SocketCanPort::apply_error_frame(std::uint32_t can_id, const std::uint8_t (&data)[8]) noexcept {
  ++counters_.error_frames;
  const std::uint32_t cls = can_id & CAN_ERR_MASK;
  if ((cls & (CAN_ERR_TX_TIMEOUT | CAN_ERR_ACK)) != 0u) ++counters_.tx_errors;
  if ((cls & CAN_ERR_PROT) != 0u) {
    if ((data[2] & CAN_ERR_PROT_TX) != 0u) {
      ++counters_.tx_errors;
    } else {
      ++counters_.rx_errors;
    }
  }
  if ((cls & CAN_ERR_CRTL) != 0u) {
    const std::uint8_t c = data[1];
    if ((c & CAN_ERR_CRTL_RX_OVERFLOW) != 0u) {  // the controller lost frames
      ++counters_.rx_lost;
      overrun_pending_ = true;
    }
    if ((c & CAN_ERR_CRTL_TX_OVERFLOW) != 0u) ++counters_.tx_errors;
    if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0u) {
      if (state_ != CanState::bus_off) set_state(CanState::error_passive);
    } else if ((c & CAN_ERR_CRTL_ACTIVE) != 0u) {
      set_state(CanState::error_active);
    }
  }
  if ((cls & CAN_ERR_CNT) != 0u) {
    counters_.tec = data[6];
    counters_.rec = data[7];
  }
  if ((cls & CAN_ERR_RESTARTED) != 0u) {
    set_state(CanState::error_active);
    counters_.tec = 0;
    counters_.rec = 0;
  }
  if ((cls & CAN_ERR_BUSOFF) != 0u) {
    set_state(CanState::bus_off);
    counters_.tec = 256;
  }
}

}  // namespace hal
